// fastorient.control._visp_servo: the final approach with ViSP's image-moment visual servoing.
//
// One class, MomentServo, wraps a vpServo (EYEINHAND_CAMERA) whose features are ViSP's moment
// features of the FastOrient target's mask, as in ViSP's servoMoment examples:
//   - vpFeatureMomentGravityCenterNormalized (xn, yn): the object's centre (times an), driven to 0;
//   - vpFeatureMomentAreaNormalized (an = Z* sqrt(a*/a)): driven to Z*, i.e. the image area a*
//     that means grasp distance.
// The servo moves the camera with the three translations only: the rotation about the optical
// axis is the wrist rules' business (they turn wrist_3 before the servo starts), so the wrist is
// held (wx = wy = wz = 0). The in-plane angle alpha is measured (vpMomentAlpha) and reported,
// never servoed. The control law (current interaction matrix, pseudo-inverse) is ViSP's; this
// file only builds the moment objects, keeps the desired state and converts to and from numpy.
//
// Conventions are ViSP's: normalized image coordinates x = (u - u0) / px (right),
// y = (v - v0) / py (down), camera z forward; the twist (vx, vy, vz, wx, wy, wz) is the camera's
// velocity in its own frame; alpha = 0.5 atan2(2 mu11, mu20 - mu02) in those coordinates, which
// is clockwise on screen (the opposite sign of FastOrient's object_angle).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpConfig.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpMomentAlpha.h>
#include <visp3/core/vpMomentAreaNormalized.h>
#include <visp3/core/vpMomentCentered.h>
#include <visp3/core/vpMomentDatabase.h>
#include <visp3/core/vpMomentGravityCenter.h>
#include <visp3/core/vpMomentGravityCenterNormalized.h>
#include <visp3/core/vpMomentObject.h>
#include <visp3/core/vpPoint.h>
#include <visp3/visual_features/vpFeatureMomentAreaNormalized.h>
#include <visp3/visual_features/vpFeatureMomentGravityCenterNormalized.h>
#include <visp3/vs/vpServo.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#ifdef VISP_MOMENTS_COMBINE_MATRICES
// In that build mode the features below also need vpFeatureMomentCentered/Basic in a feature
// database; Debian's ViSP 3.5 and 3.6 are built without it.
#error "fastorient's servo expects ViSP built without VISP_MOMENTS_COMBINE_MATRICES"
#endif

namespace py = pybind11;

namespace {

// Order of the moment objects: the features need 2 (dense objects); the measured angle
// (vpMomentAlpha) looks at third-order centred moments. Kept at 4 as it has always been.
constexpr unsigned int kMomentOrder = 4;
// Vertices of the synthetic disc that stands for the desired object (a multiple of 4 keeps its
// centre exact).
constexpr int kDesiredPolygonVertices = 32;

// Runs OpenMP regions started by this thread on one thread, for the scope's lifetime; the
// previous setting (a per-thread OpenMP variable) is restored on exit.
class SerialOpenMP {
 public:
#ifdef _OPENMP
  SerialOpenMP() : previous_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SerialOpenMP() { omp_set_num_threads(previous_); }

 private:
  int previous_;
#endif
};

// Wrap an axis angle into (-pi/2, pi/2]: an object's long axis, and so a parallel gripper's
// grasp, is the same after half a turn. Exactly fastorient.vision.axial.wrap_axial (the project's
// convention, MATLAB regionprops' Orientation): a + pi floor((pi/2 - a) / pi), then one half turn
// more when rounding left the result an ulp outside the range; +pi/2 stays, -pi/2 becomes +pi/2;
// non-finite input gives NaN.
double wrap_axial(double angle) {
  if (!std::isfinite(angle)) return std::numeric_limits<double>::quiet_NaN();
  const double half_pi = M_PI / 2.0;
  double a = angle + M_PI * std::floor((half_pi - angle) / M_PI);
  if (a > half_pi)
    a -= M_PI;
  else if (a <= -half_pi)
    a += M_PI;
  return a;
}

// The moments and the two features of one object (current or desired), linked in ViSP's moment
// database. Non-copyable: the database and the features keep references to members.
struct MomentFeatures {
  vpMomentDatabase db;
  vpMomentGravityCenter g;
  vpMomentCentered mc;
  vpMomentAreaNormalized an;
  vpMomentGravityCenterNormalized gn;
  vpMomentAlpha alpha;  // default constructed = reference alpha in [-pi/2, pi/2]
  vpFeatureMomentGravityCenterNormalized f_gn;
  vpFeatureMomentAreaNormalized f_an;

  MomentFeatures(double a_star, double z_star)
      : an(a_star, z_star), f_gn(db, 0.0, 0.0, 1.0), f_an(db, 0.0, 0.0, 1.0) {
    g.linkTo(db);
    mc.linkTo(db);
    an.linkTo(db);
    gn.linkTo(db);
    alpha.linkTo(db);
  }
  MomentFeatures(const MomentFeatures &) = delete;
  MomentFeatures &operator=(const MomentFeatures &) = delete;

  // Compute the moments in dependency order (vpMomentCommon's order).
  void update_moments(vpMomentObject &obj) {
    db.updateAll(obj);
    g.compute();
    mc.compute();
    an.compute();
    gn.compute();
    alpha.compute();
  }

  // The features (values and interaction matrices) for the plane 1/Z = A x + B y + C, from the
  // moments of the last update_moments().
  void update_features(double A, double B, double C) {
    f_gn.update(A, B, C);
    f_an.update(A, B, C);
  }

  // Major/minor axis ratio from the centred second-order moments (1 for a disc).
  double elongation() const {
    const double mu20 = mc.get(2, 0), mu02 = mc.get(0, 2), mu11 = mc.get(1, 1);
    const double root = std::sqrt((mu20 - mu02) * (mu20 - mu02) + 4.0 * mu11 * mu11);
    const double l1 = 0.5 * (mu20 + mu02 + root), l2 = 0.5 * (mu20 + mu02 - root);
    if (l2 <= 0.0) return std::numeric_limits<double>::infinity();
    return std::sqrt(l1 / l2);
  }
};

void require_positive(double value, const char *name) {
  if (!std::isfinite(value) || value <= 0.0) {
    std::ostringstream msg;
    msg << name << " must be a finite positive number, got " << value;
    throw std::invalid_argument(msg.str());
  }
}

py::array_t<double> to_numpy(const std::vector<double> &v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

// What one measurement of the mask gives, in the units of the features and in pixels.
struct Measurement {
  double xn = 0, yn = 0, an = 0, alpha = 0;  // ViSP features (normalized coordinates, metres, rad)
  double area_px = 0;                        // object area in pixels
  double u = 0, v = 0;                       // centroid in pixels
  double elongation = 0;                     // major/minor axis ratio
};

// The result of one servo step.
struct StepResult {
  std::vector<double> twist;  // (vx, vy, vz, wx, wy, wz), camera frame, m/s and rad/s
  std::vector<double> error;  // (xn - xn*, yn - yn*, an - an*)
  double error_norm = 0;      // Euclidean norm of the error vector
  unsigned int rank = 0;      // rank of the task Jacobian
  Measurement features;
};

class MomentServo {
 public:
  MomentServo(double px, double py, double u0, double v0, unsigned int width, unsigned int height,
              double desired_area_px, double desired_depth, double lambda_, unsigned int threshold,
              double min_area_px)
      : cam_(px, py, u0, v0), width_(width), height_(height), threshold_(threshold),
        min_area_px_(min_area_px), current_(1.0, 1.0), desired_(1.0, 1.0) {
    require_positive(px, "px");
    require_positive(py, "py");
    if (!std::isfinite(u0) || !std::isfinite(v0)) throw std::invalid_argument("u0 and v0 must be finite");
    if (width == 0 || height == 0) throw std::invalid_argument("width and height must be positive");
    if (threshold > 254) throw std::invalid_argument("threshold must be in [0, 254]");
    if (!std::isfinite(min_area_px) || min_area_px < 1.0) throw std::invalid_argument("min_area_px must be >= 1");
    set_desired(desired_area_px, desired_depth);
    set_gain(lambda_);

    // vpServo keeps pointers to the features and owns none of them.
    task_.setServo(vpServo::EYEINHAND_CAMERA);
    task_.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
    task_.addFeature(current_.f_gn, desired_.f_gn);
    task_.addFeature(current_.f_an, desired_.f_an);
    // The three translations; the wrist is held (no rotation at all).
    vpColVector dof(6, 0.0);
    dof[0] = dof[1] = dof[2] = 1.0;
    task_.setCameraDoF(dof);
  }

  void set_desired(double desired_area_px, double desired_depth) {
    require_positive(desired_area_px, "desired_area_px");
    require_positive(desired_depth, "desired_depth");
    std::lock_guard<std::mutex> lock(mutex_);
    desired_area_px_ = desired_area_px;
    desired_depth_ = desired_depth;
    // ViSP's area is the dense object's m00 in normalized image coordinates.
    const double a_star = desired_area_px / (cam_.get_px() * cam_.get_py());
    for (MomentFeatures *m : {&current_, &desired_}) {
      m->an.setDesiredArea(a_star);
      m->an.setDesiredDepth(desired_depth);
    }
    // The desired object: a disc of area a* centred on the optical axis, so that xn* = yn* = 0
    // and an* = Z*. Its shape and angle do not matter with the current interaction matrix.
    desired_disc(desired_object_);
    desired_.update_moments(desired_object_);
    desired_.update_features(0.0, 0.0, 1.0 / desired_depth_);
  }

  void set_gain(double lambda_) {
    require_positive(lambda_, "lambda_");
    std::lock_guard<std::mutex> lock(mutex_);
    task_.setLambda(lambda_);
  }

  // Moments of the mask without servoing: for the supervisor's bookkeeping and for tests.
  Measurement measure(const py::array &mask) {
    auto image = checked_mask(mask);
    const unsigned char threshold = mask_threshold(mask);
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    compute_object(image, threshold, object_);
    current_.update_moments(object_);
    return measurement();
  }

  StepResult step(const py::array &mask, std::optional<double> depth) {
    auto image = checked_mask(mask);
    const unsigned char threshold = mask_threshold(mask);
    if (depth) require_positive(*depth, "depth");

    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    compute_object(image, threshold, object_);

    // The plane of the object, 1/Z = C (fronto-parallel). Without a measured depth, an itself is
    // the depth estimate: an = Z* sqrt(a*/a) is exact for a planar object parallel to the image.
    current_.update_moments(object_);
    const double z = depth ? *depth : current_.an.get()[0];
    current_.update_features(0.0, 0.0, 1.0 / z);

    const vpColVector v = task_.computeControlLaw();
    const vpColVector e = task_.getError();

    StepResult result;
    result.twist.assign(v.data, v.data + v.size());
    result.error.assign(e.data, e.data + e.size());
    result.error_norm = e.frobeniusNorm();
    result.rank = task_.getTaskRank();
    result.features = measurement();
    for (double x : result.twist)
      if (!std::isfinite(x)) throw std::runtime_error("ViSP returned a non-finite twist (degenerate mask?)");
    return result;
  }

  double px() const { return cam_.get_px(); }
  double py() const { return cam_.get_py(); }
  double u0() const { return cam_.get_u0(); }
  double v0() const { return cam_.get_v0(); }
  unsigned int width() const { return width_; }
  unsigned int height() const { return height_; }
  double desired_area_px() const { return desired_area_px_; }
  double desired_depth() const { return desired_depth_; }

 private:
  using MaskArray = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;

  MaskArray checked_mask(const py::array &mask) const {
    const char kind = mask.dtype().kind();
    const bool is_u8 = kind == 'u' && mask.itemsize() == 1;
    if (!is_u8 && kind != 'b')
      throw std::invalid_argument("mask must be a uint8 or bool array, got dtype " +
                                  std::string(py::str(mask.dtype())));
    if (mask.ndim() != 2) {
      std::ostringstream msg;
      msg << "mask must be 2-D (HxW), got " << mask.ndim() << " dimensions";
      throw std::invalid_argument(msg.str());
    }
    if (mask.shape(0) != static_cast<py::ssize_t>(height_) || mask.shape(1) != static_cast<py::ssize_t>(width_)) {
      std::ostringstream msg;
      msg << "mask shape (" << mask.shape(0) << ", " << mask.shape(1) << ") does not match the camera's ("
          << height_ << ", " << width_ << ")";
      throw std::invalid_argument(msg.str());
    }
    // A view of uint8 C-contiguous data, or a converted copy (bool, strided).
    return MaskArray::ensure(mask);
  }

  // Bool masks become 0/1 bytes; uint8 masks use the configured threshold (strictly above).
  unsigned char mask_threshold(const py::array &mask) const {
    return mask.dtype().kind() == 'b' ? 0 : static_cast<unsigned char>(threshold_);
  }

  // Runs without the GIL. Only the object's bounding box goes to ViSP, with the principal point
  // shifted by the crop's corner: the normalized coordinates, hence every moment, are unchanged,
  // and vpMomentObject::fromImage (which visits every pixel) has far fewer to visit.
  void compute_object(const MaskArray &mask, unsigned char threshold, vpMomentObject &obj) const {
    const unsigned char *data = mask.data();
    unsigned int row0 = height_, row1 = 0, col0 = width_, col1 = 0;
    for (unsigned int r = 0; r < height_; ++r) {
      const unsigned char *row = data + static_cast<size_t>(r) * width_;
      unsigned int c = 0;
      while (c < width_ && row[c] <= threshold) ++c;
      if (c == width_) continue;
      unsigned int last = width_ - 1;
      while (row[last] <= threshold) --last;
      row0 = std::min(row0, r);
      row1 = r;
      col0 = std::min(col0, c);
      col1 = std::max(col1, last);
    }
    if (row0 == height_) {
      std::ostringstream msg;
      msg << "mask holds no object: no pixel above the threshold " << static_cast<int>(threshold);
      throw std::invalid_argument(msg.str());
    }
    const unsigned int rows = row1 - row0 + 1, cols = col1 - col0 + 1;
    vpImage<unsigned char> crop(rows, cols);
    for (unsigned int r = 0; r < rows; ++r)
      std::copy_n(data + static_cast<size_t>(row0 + r) * width_ + col0, cols, crop[r]);
    const vpCameraParameters crop_cam(cam_.get_px(), cam_.get_py(), cam_.get_u0() - col0, cam_.get_v0() - row0);

    obj.setType(vpMomentObject::DENSE_FULL_OBJECT);
    {
      // ViSP parallelises fromImage with OpenMP; on a small, busy machine the thread start-up and
      // barriers cost ten times the work (8 ms against 0.5 ms for 640x480 on 2 loaded cores).
      SerialOpenMP serial;
      obj.fromImage(crop, threshold, crop_cam);
    }
    const double area_px = obj.get(0, 0) * cam_.get_px() * cam_.get_py();
    if (area_px < min_area_px_) {
      std::ostringstream msg;
      msg << "mask holds no object: " << area_px << " px above the threshold, fewer than min_area_px = "
          << min_area_px_;
      throw std::invalid_argument(msg.str());
    }
  }

  // A dense polygon approximating a disc of area a* centred on the optical axis.
  void desired_disc(vpMomentObject &obj) const {
    const double a_star = current_.an.getDesiredArea();
    // The inscribed N-gon of radius r has area (N/2) r^2 sin(2 pi / N).
    const double n = kDesiredPolygonVertices;
    const double r = std::sqrt(a_star / (0.5 * n * std::sin(2.0 * M_PI / n)));
    std::vector<vpPoint> points;
    // ViSP wants the vertices clockwise as seen in the image (y down: increasing t), the first
    // vertex repeated; the other way round its m00 comes out negative.
    for (int k = 0; k <= kDesiredPolygonVertices; ++k) {
      const double t = 2.0 * M_PI * (k % kDesiredPolygonVertices) / n;
      vpPoint p;
      p.set_x(r * std::cos(t));
      p.set_y(r * std::sin(t));
      points.push_back(p);
    }
    obj.setType(vpMomentObject::DENSE_POLYGON);
    obj.fromVector(points);
  }

  Measurement measurement() const {
    Measurement m;
    m.xn = current_.gn.get()[0];
    m.yn = current_.gn.get()[1];
    m.an = current_.an.get()[0];
    m.alpha = current_.alpha.get();
    m.area_px = current_.g.getObject().get(0, 0) * cam_.get_px() * cam_.get_py();
    m.u = cam_.get_u0() + current_.g.getXg() * cam_.get_px();
    m.v = cam_.get_v0() + current_.g.getYg() * cam_.get_py();
    m.elongation = current_.elongation();
    return m;
  }

  vpCameraParameters cam_;
  unsigned int width_, height_, threshold_;
  double min_area_px_;
  double desired_area_px_ = 0, desired_depth_ = 0;
  std::mutex mutex_;
  // The moment objects outlive each step: ViSP's moments keep a pointer to the last one.
  vpMomentObject object_{kMomentOrder};
  vpMomentObject desired_object_{kMomentOrder};
  // Declared before the task, so destroyed after it (the task points at their features).
  MomentFeatures current_;
  MomentFeatures desired_;
  vpServo task_;  // xn, yn, an with vx, vy, vz
};

}  // namespace

PYBIND11_MODULE(_visp_servo, m) {
  m.doc() = "ViSP image-moment visual servoing (vpServo + vpFeatureMoment*) for FastOrient's final approach.";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const vpException &e) {
      PyErr_SetString(PyExc_RuntimeError, (std::string("ViSP: ") + e.getStringMessage()).c_str());
    }
  });

  py::class_<Measurement>(m, "Measurement", "Moment features of one mask (ViSP conventions).")
      .def_readonly("xn", &Measurement::xn, "normalized centre x: xg * an (about metres)")
      .def_readonly("yn", &Measurement::yn, "normalized centre y: yg * an (about metres)")
      .def_readonly("an", &Measurement::an, "normalized area Z* sqrt(a*/a): the depth estimate (m)")
      .def_readonly("alpha", &Measurement::alpha, "principal-axis angle, rad, [-pi/2, pi/2], clockwise on screen")
      .def_readonly("area_px", &Measurement::area_px, "object area in pixels")
      .def_readonly("u", &Measurement::u, "centroid column in pixels")
      .def_readonly("v", &Measurement::v, "centroid row in pixels")
      .def_readonly("elongation", &Measurement::elongation, "major/minor axis ratio")
      .def("__repr__", [](const Measurement &s) {
        std::ostringstream o;
        o << "Measurement(xn=" << s.xn << ", yn=" << s.yn << ", an=" << s.an << ", alpha=" << s.alpha
          << ", area_px=" << s.area_px << ", u=" << s.u << ", v=" << s.v << ", elongation=" << s.elongation << ")";
        return o.str();
      });

  py::class_<StepResult>(m, "StepResult", "One servo step: camera twist and feature error.")
      .def_property_readonly("twist", [](const StepResult &r) { return to_numpy(r.twist); },
                             "(vx, vy, vz, wx, wy, wz) of the camera in its own frame, m/s and rad/s "
                             "(the rotations are always 0)")
      .def_property_readonly("error", [](const StepResult &r) { return to_numpy(r.error); },
                             "(xn - xn*, yn - yn*, an - an*), metres")
      .def_readonly("error_norm", &StepResult::error_norm, "norm of the error vector")
      .def_readonly("rank", &StepResult::rank, "rank of the task Jacobian")
      .def_readonly("features", &StepResult::features, "the current Measurement");

  py::class_<MomentServo>(m, "MomentServo", R"doc(
Image-based visual servo on image moments (ViSP vpServo, EYEINHAND_CAMERA).

Drives the target's mask to the image centre (xn = yn = 0) and to the grasp distance
(an = Z*, i.e. image area = desired_area_px) with the camera's three translations, using the
current interaction matrix. The wrist is held: the twist never rotates the camera (the rotation
about the optical axis is the wrist rules' job, done before the servo runs).

Args:
    px, py: focal lengths in pixels (K[0,0], K[1,1]).
    u0, v0: principal point in pixels (K[0,2], K[1,2]).
    width, height: image size; masks must be (height, width).
    desired_area_px: the target's image area (pixels) at grasp distance.
    desired_depth: the grasp distance Z* (m); an is expressed in the same unit.
    lambda_: constant gain (1/s).
    threshold: uint8 masks count pixels strictly above it (bool masks: True).
    min_area_px: fewer object pixels than this is an empty mask (ValueError).
)doc")
      .def(py::init<double, double, double, double, unsigned int, unsigned int, double, double, double,
                    unsigned int, double>(),
           py::arg("px"), py::arg("py"), py::arg("u0"), py::arg("v0"), py::arg("width"), py::arg("height"),
           py::arg("desired_area_px"), py::arg("desired_depth"), py::arg("lambda_") = 0.5,
           py::arg("threshold") = 127, py::arg("min_area_px") = 20.0)
      .def("step", &MomentServo::step, py::arg("mask"), py::arg("depth") = py::none(), R"doc(
One servo step on the target's mask.

Args:
    mask: HxW uint8 (object > threshold) or bool array of the target alone.
    depth: a measured object depth (m) for the interaction matrix; None uses an.

Returns:
    StepResult with the camera twist, the feature error and the current features.

Raises:
    ValueError: wrong dtype or shape, or no object in the mask.
)doc")
      .def("measure", &MomentServo::measure, py::arg("mask"), "Moment features of a mask, without servoing.")
      .def("set_desired", &MomentServo::set_desired, py::arg("desired_area_px"), py::arg("desired_depth"),
           "Change the grasp area (pixels) and depth (m).")
      .def("set_gain", &MomentServo::set_gain, py::arg("lambda_"), "Change the constant gain lambda_ (1/s).")
      .def_property_readonly("px", &MomentServo::px)
      .def_property_readonly("py", &MomentServo::py)
      .def_property_readonly("u0", &MomentServo::u0)
      .def_property_readonly("v0", &MomentServo::v0)
      .def_property_readonly("width", &MomentServo::width)
      .def_property_readonly("height", &MomentServo::height)
      .def_property_readonly("desired_area_px", &MomentServo::desired_area_px)
      .def_property_readonly("desired_depth", &MomentServo::desired_depth);

  m.def("wrap_axial", &wrap_axial, py::arg("angle"),
        "Wrap an axis angle (rad) into (-pi/2, pi/2], exactly as fastorient.vision.axial.wrap_axial "
        "(-pi/2 becomes +pi/2; non-finite gives NaN).");
  m.attr("MOMENT_ORDER") = kMomentOrder;
  m.attr("VISP_VERSION") = std::to_string(VISP_VERSION_MAJOR) + "." + std::to_string(VISP_VERSION_MINOR) + "." +
                           std::to_string(VISP_VERSION_PATCH);
}
