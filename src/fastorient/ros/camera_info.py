"""Camera calibration files (the ROS camera-calibration YAML) -> sensor_msgs/CameraInfo.

The format is the one ``camera_calibration`` writes and ``camera_calibration_parsers`` reads::

    image_width: 640
    image_height: 480
    camera_name: ps3eye
    camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
    distortion_model: plumb_bob
    distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, t1, t2, k3]}
    rectification_matrix: {rows: 3, cols: 3, data: [...]}
    projection_matrix: {rows: 3, cols: 4, data: [...]}

:func:`load_calibration` checks every field (a wrong size or a non-number names the file and the
key) and returns a plain :class:`Calibration`; :func:`to_camera_info` turns it into a message
for a given frame size, scaling the intrinsics when the frames are not the calibrated size.
``camera_info_url`` strings (``file:///...``, ``package://pkg/...`` or a bare path) are resolved
by :func:`resolve_url`, after camera_info_manager's substitutions (:func:`expand_url`:
``${NAME}`` = the camera's name, ``${ROS_HOME}`` = ``$ROS_HOME`` or ``~/.ros``; an empty URL is
camera_info_manager's default ``file://${ROS_HOME}/camera_info/${NAME}.yaml``).
:func:`save_calibration` writes the same format (``set_camera_info``, so that
``cameracalibrator.py`` can commit a calibration), and :func:`uncalibrated` is the CameraInfo
camera_info_manager publishes without a calibration (all-zero matrices: consumers that need
intrinsics refuse it and say so).
"""
import math
import os
from dataclasses import dataclass

import yaml


class CalibrationError(ValueError):
    """A calibration file that cannot be used; the message names the file and the field."""


@dataclass
class Calibration:
    """The content of a calibration file (matrices row-major, as in CameraInfo)."""

    width: int
    height: int
    camera_name: str
    K: list
    D: list
    R: list
    P: list
    distortion_model: str
    path: str = ""


_MATRICES = {  # key -> (rows, cols); None = any
    "camera_matrix": (3, 3),
    "distortion_coefficients": (1, None),
    "rectification_matrix": (3, 3),
    "projection_matrix": (3, 4),
}


DEFAULT_URL = "file://${ROS_HOME}/camera_info/${NAME}.yaml"


def calibration_url(camera_info_url=None, calibration_file=None):
    """The URL a camera uses: ``~camera_info_url``, else its alias ``~calibration_file``, else
    camera_info_manager's :data:`DEFAULT_URL` (the one home of the default)."""
    return camera_info_url or calibration_file or DEFAULT_URL


def check_camera_name(name):
    """camera_info_manager's rule for camera names: non-empty, letters, digits and ``_`` only.

    Raises:
        ValueError: the name breaks it (as a node_params check: the node names the parameter).
    """
    if not name or not all(c.isalnum() or c == "_" for c in name) or not name.isascii():
        raise ValueError("must be a non-empty name of letters, digits and _ (camera_info_manager's rule)")


def ros_home():
    """``$ROS_HOME``, else ``~/.ros`` (as roslib and camera_info_manager resolve it)."""
    return os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")


def expand_url(url, camera_name):
    """camera_info_manager's substitutions: ``${NAME}``, ``${ROS_HOME}``; "" = :data:`DEFAULT_URL`.

    Raises:
        CalibrationError: another ``${...}`` variable, or ``${NAME}`` with an empty camera name.
    """
    url = url or DEFAULT_URL
    if "${NAME}" in url and not camera_name:
        raise CalibrationError(f"camera_info_url {url!r} uses ${{NAME}} but the camera has no name")
    out = url.replace("${NAME}", camera_name).replace("${ROS_HOME}", ros_home())
    if "${" in out:
        raise CalibrationError(f"camera_info_url {url!r}: only ${{NAME}} and ${{ROS_HOME}} are substituted")
    return out


def resolve_url(url):
    """Turn a camera_info_url (file://, package:// or a plain path) into a file path.

    Args:
        url: ``file:///abs/path.yaml``, ``package://pkg/rel/path.yaml`` or a path.

    Returns:
        The file system path (not checked for existence).

    Raises:
        CalibrationError: an unsupported scheme or an unknown package.
    """
    if url.startswith("file://"):
        return url[len("file://"):]
    if url.startswith("package://"):
        rest = url[len("package://"):]
        pkg, _, rel = rest.partition("/")
        import rospkg  # only needed for package:// URLs

        try:
            return os.path.join(rospkg.RosPack().get_path(pkg), rel)
        except rospkg.ResourceNotFound as err:
            raise CalibrationError(f"camera_info_url {url!r}: unknown package {pkg!r}") from err
    if "://" in url:
        raise CalibrationError(f"camera_info_url {url!r}: only file:// and package:// are supported")
    return os.path.expanduser(url)


def _matrix(doc, key, path):
    """Read one {rows, cols, data} block and check its shape and numbers."""
    block = doc.get(key)
    if not isinstance(block, dict) or "data" not in block:
        raise CalibrationError(f"{path}: '{key}' is missing or has no 'data' list")
    rows, cols = _MATRICES[key]
    data = block["data"]
    if not isinstance(data, list):
        raise CalibrationError(f"{path}: '{key}.data' is not a list")
    try:
        values = [float(v) for v in data]
    except (TypeError, ValueError) as err:
        raise CalibrationError(f"{path}: '{key}.data' holds a non-number") from err
    if not all(math.isfinite(v) for v in values):
        raise CalibrationError(f"{path}: '{key}.data' holds a NaN or infinity")
    r, c = block.get("rows", rows), block.get("cols", cols)
    if (rows is not None and r != rows) or (cols is not None and c != cols):
        raise CalibrationError(f"{path}: '{key}' must be {rows}x{cols or 'N'}, file says {r}x{c}")
    if len(values) != r * c:
        raise CalibrationError(f"{path}: '{key}' is {r}x{c} but has {len(values)} numbers")
    return values


def load_calibration(path):
    """Read and check a camera-calibration YAML file.

    Args:
        path: the file (a camera_info_url is resolved first).

    Returns:
        Calibration.

    Raises:
        CalibrationError: the file is missing, unreadable, not YAML, or a field is wrong.
    """
    path = resolve_url(path)
    try:
        with open(path, encoding="utf-8") as fh:
            doc = yaml.safe_load(fh)
    except OSError as err:
        raise CalibrationError(f"cannot read calibration file {path}: {err.strerror}") from err
    except yaml.YAMLError as err:
        raise CalibrationError(f"calibration file {path} is not valid YAML: {err}") from err
    if not isinstance(doc, dict):
        raise CalibrationError(f"calibration file {path} does not hold a YAML mapping")
    try:
        width, height = int(doc["image_width"]), int(doc["image_height"])
    except (KeyError, TypeError, ValueError) as err:
        raise CalibrationError(f"{path}: image_width and image_height must be integers") from err
    if width <= 0 or height <= 0:
        raise CalibrationError(f"{path}: image size {width}x{height} is not positive")
    K = _matrix(doc, "camera_matrix", path)
    if K[0] <= 0 or K[4] <= 0:
        raise CalibrationError(f"{path}: camera_matrix focal lengths must be positive")
    return Calibration(
        width=width, height=height, camera_name=str(doc.get("camera_name", "")),
        K=K, D=_matrix(doc, "distortion_coefficients", path),
        R=_matrix(doc, "rectification_matrix", path), P=_matrix(doc, "projection_matrix", path),
        distortion_model=str(doc.get("distortion_model", "plumb_bob")), path=path)


def scaled(calib, width, height):
    """Return K and P scaled from the calibrated size to width x height.

    A pinhole model scales linearly with the image (binning, or an image folder whose frames are
    not the calibrated size); distortion coefficients are unit-free and stay.

    Returns:
        (K, P) as lists of 9 and 12 floats.
    """
    sx, sy = width / calib.width, height / calib.height
    K, P = list(calib.K), list(calib.P)
    for m, (fx, cx, fy, cy) in ((K, (0, 2, 4, 5)), (P, (0, 2, 5, 6))):
        m[fx] *= sx
        m[cx] *= sx
        m[fy] *= sy
        m[cy] *= sy
    P[3] *= sx  # Tx = -fx' * baseline scales with fx (stereo; 0 for a monocular camera)
    P[7] *= sy
    return K, P


def to_camera_info(calib, header=None, width=None, height=None):
    """Build a sensor_msgs/CameraInfo for frames of width x height (default: the calibrated size).

    Args:
        calib: a Calibration.
        header: std_msgs/Header to copy (stamp, frame_id), or None.
        width, height: the size of the frames the info goes with.

    Returns:
        sensor_msgs/CameraInfo.
    """
    from sensor_msgs.msg import CameraInfo  # keeps the loader importable without ROS messages

    width = calib.width if width is None else int(width)
    height = calib.height if height is None else int(height)
    K, P = scaled(calib, width, height)
    msg = CameraInfo()
    if header is not None:
        msg.header = header
    msg.width, msg.height = width, height
    msg.distortion_model = calib.distortion_model
    msg.D, msg.K, msg.R, msg.P = list(calib.D), K, list(calib.R), P
    return msg


def uncalibrated(width, height, camera_name=""):
    """A Calibration with all-zero matrices: camera_info_manager's "not calibrated" CameraInfo."""
    return Calibration(width=int(width), height=int(height), camera_name=camera_name, K=[0.0] * 9,
                       D=[], R=[0.0] * 9, P=[0.0] * 12, distortion_model="", path="")


def is_calibrated(calib):
    """True when the calibration has positive focal lengths."""
    return calib.K[0] > 0 and calib.K[4] > 0


def calibration_from_camera_info(msg, camera_name):
    """A Calibration from a sensor_msgs/CameraInfo (what set_camera_info receives).

    Raises:
        CalibrationError: wrong matrix sizes, non-finite numbers or a non-positive size.
    """
    width, height = int(msg.width), int(msg.height)
    if width <= 0 or height <= 0:
        raise CalibrationError(f"CameraInfo image size {width}x{height} is not positive")
    fields = {"K": (list(msg.K), 9), "R": (list(msg.R), 9), "P": (list(msg.P), 12)}
    for name, (values, n) in fields.items():
        if len(values) != n or not all(math.isfinite(float(v)) for v in values):
            raise CalibrationError(f"CameraInfo {name} must be {n} finite numbers")
    D = [float(v) for v in msg.D]
    if not all(math.isfinite(v) for v in D):
        raise CalibrationError("CameraInfo D must be finite numbers")
    if fields["K"][0][0] <= 0 or fields["K"][0][4] <= 0:
        raise CalibrationError("CameraInfo K has non-positive focal lengths")
    return Calibration(width=width, height=height, camera_name=camera_name,
                       K=[float(v) for v in msg.K], D=D, R=[float(v) for v in msg.R],
                       P=[float(v) for v in msg.P], distortion_model=msg.distortion_model or "plumb_bob")


def save_calibration(url, calib):
    """Write ``calib`` as a camera-calibration YAML at ``url`` (file://, package:// or a path).

    The folder is created if needed; the file is replaced atomically (written beside, then renamed).

    Returns:
        The path written.

    Raises:
        CalibrationError: the URL cannot be resolved or the file cannot be written.
    """
    path = resolve_url(url)
    doc = {
        "image_width": calib.width, "image_height": calib.height, "camera_name": calib.camera_name,
        "camera_matrix": {"rows": 3, "cols": 3, "data": list(calib.K)},
        "distortion_model": calib.distortion_model,
        "distortion_coefficients": {"rows": 1, "cols": len(calib.D), "data": list(calib.D)},
        "rectification_matrix": {"rows": 3, "cols": 3, "data": list(calib.R)},
        "projection_matrix": {"rows": 3, "cols": 4, "data": list(calib.P)},
    }
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(tmp, "w", encoding="utf-8") as fh:
            yaml.safe_dump(doc, fh, default_flow_style=None, sort_keys=False)
        os.replace(tmp, path)
    except OSError as err:
        raise CalibrationError(f"cannot write calibration file {path}: {err.strerror}") from err
    return path
