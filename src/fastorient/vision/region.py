"""Connected regions and their regionprops-like features (Algorithm 1's feature extraction),
and where a region lies in the image: over its centre, how near it, cut by its border.

Split out of :mod:`fastorient.vision.steps`, which re-exports these names.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Tuple

import cv2
import numpy as np

from fastorient.vision.axial import wrap_axial


@dataclass
class Region:
    """One connected region and its regionprops-like features (pixels, image coordinates).

    ``orientation`` is MATLAB's regionprops Orientation in radians: the angle of the long axis
    of the ellipse with the same second moments, from the image +x axis, counter-clockwise as
    seen on screen (image y points down), in (-pi/2, pi/2]. The shape fields are ``None`` until
    :func:`region_shape` has been applied.
    """

    label: int
    area: int
    centroid: Tuple[float, float]
    bbox: Tuple[int, int, int, int]
    orientation: Optional[float] = None
    major_axis: Optional[float] = None
    minor_axis: Optional[float] = None
    contour: Optional[np.ndarray] = None

    @property
    def elongation(self) -> float:
        """Major/minor axis ratio (inf for a one-pixel-thin region)."""
        if self.major_axis is None:
            raise ValueError("shape not computed; call region_shape first")
        return self.major_axis / self.minor_axis if self.minor_axis > 0 else math.inf


def shape_from_moments(moments: dict) -> Tuple[float, float, float]:
    """Orientation, major and minor axis lengths from image moments (``cv2.moments``).

    Paper: "regionprops returns ... the angle of the long axis of an ellipse that has the same
    second moment of inertia as the object region, with respect to the horizon". With image y
    down, MATLAB's Orientation is ``-0.5 * atan2(2 mu11, mu20 - mu02)``; the axis lengths are
    ``4 sqrt(eigenvalue)`` of the normalised central second moments (as scikit-image's).

    Returns:
        ``(orientation, major, minor)``; orientation in (-pi/2, pi/2].
    """
    m00 = moments["m00"]
    if m00 <= 0:
        raise ValueError("empty region: m00 = 0")
    a, b, c = moments["mu20"] / m00, moments["mu11"] / m00, moments["mu02"] / m00
    orientation = wrap_axial(-0.5 * math.atan2(2.0 * b, a - c))
    root = math.sqrt(((a - c) / 2.0) ** 2 + b * b)
    l1 = (a + c) / 2.0 + root
    l2 = max((a + c) / 2.0 - root, 0.0)
    return orientation, 4.0 * math.sqrt(l1), 4.0 * math.sqrt(l2)


def region_shape(labels: np.ndarray, region: Region) -> Region:
    """Fill in ``region``'s orientation and axis lengths from the moments of its pixels.

    Only the region's bounding box is read, so the cost is that of the object, not the frame.
    """
    x, y, w, h = region.bbox
    roi = cv2.compare(labels[y:y + h, x:x + w], region.label, cv2.CMP_EQ)
    region.orientation, region.major_axis, region.minor_axis = shape_from_moments(
        cv2.moments(roi, binaryImage=True))
    return region


def regions(mask: np.ndarray, min_area: int = 0, max_area: Optional[int] = None,
            with_shape: bool = True) -> Tuple[np.ndarray, List[Region]]:
    """Connected regions (8-connected) with centroid, bounding box and (optionally) shape.

    Paper: "The different properties from the objects detected in the image have been measured
    using the regionprops MATLAB function ... The centroid ... The bounding box ... The
    orientation". The detector passes ``with_shape=False`` and computes the shape of the chosen
    target only.

    Args:
        mask: uint8 0/255.
        min_area, max_area: keep regions with ``min_area <= area <= max_area`` pixels.
        with_shape: also compute orientation and axis lengths for every region.

    Returns:
        ``(labels, regions)``: the int32 label image and the kept regions.
    """
    n, labels, stats, centroids = cv2.connectedComponentsWithStatsWithAlgorithm(
        mask, 8, cv2.CV_32S, cv2.CCL_GRANA)
    areas = stats[1:, cv2.CC_STAT_AREA]
    ok = areas >= min_area
    if max_area is not None:
        ok &= areas <= max_area
    found = []
    for i in np.flatnonzero(ok) + 1:
        x, y, w, h, area = (int(v) for v in stats[i])
        region = Region(label=int(i), area=area, centroid=(float(centroids[i, 0]),
                                                           float(centroids[i, 1])),
                        bbox=(x, y, w, h))
        if with_shape:
            region_shape(labels, region)
        found.append(region)
    return labels, found


def contour_regions(mask: np.ndarray, min_area: float = 0, max_area: Optional[float] = None
                    ) -> List[Region]:
    """Regions as outer contours, holes filled, with their shape (improved mode's feature step).

    Equivalent to ``fill_holes`` followed by :func:`regions`, computed from the outer contours
    (``cv2.findContours(RETR_EXTERNAL)``) and their Green's-theorem moments, which is cheaper than
    labelling the whole frame and filling holes in it. The areas are polygon areas through the
    boundary pixel centres (slightly less than the pixel counts); the orientation is the same
    second-moment definition as :func:`shape_from_moments`.

    Args:
        mask: uint8 0/255.
        min_area, max_area: keep regions with ``min_area <= area <= max_area``.

    Returns:
        The kept regions; ``label`` is the contour index and ``contour`` the (N, 1, 2) points.
    """
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    found = []
    for i, contour in enumerate(contours):
        m = cv2.moments(contour)
        area = m["m00"]
        if area <= 0 or (max_area is not None and area > max_area):
            continue
        # the polygon through the boundary pixels' centres is about half a perimeter smaller
        # than the region's pixel count, which is what min_area counts
        if area < min_area and area + 0.5 * cv2.arcLength(contour, True) + 1.0 < min_area:
            continue
        orientation, major, minor = shape_from_moments(m)
        found.append(Region(label=i, area=int(round(area)),
                            centroid=(m["m10"] / area, m["m01"] / area),
                            bbox=tuple(int(v) for v in cv2.boundingRect(contour)),
                            orientation=orientation, major_axis=major, minor_axis=minor,
                            contour=contour))
    return found


def shifted(region: Region, dx: int, dy: int) -> Region:
    """``region`` (with contour) moved by ``(dx, dy)`` pixels, in place: a part found in a crop
    put back in the frame."""
    region.contour = region.contour + np.array([dx, dy], dtype=region.contour.dtype)
    region.centroid = (region.centroid[0] + dx, region.centroid[1] + dy)
    bx, by, bw, bh = region.bbox
    region.bbox = (bx + dx, by + dy, bw, bh)
    return region


def contour_roi(region: Region) -> np.ndarray:
    """The filled contour of ``region`` over its bounding box (uint8 0/255)."""
    x, y, w, h = region.bbox
    roi = np.zeros((h, w), np.uint8)
    cv2.drawContours(roi, [region.contour - np.array([x, y], dtype=region.contour.dtype)], -1, 255,
                     thickness=cv2.FILLED)
    return roi


def centroid_distance(region: Region, image_size: Tuple[int, int]) -> float:
    """The squared distance of ``region``'s centroid from the centre of an image of
    ``image_size`` ``(width, height)``: which of the parts of touching objects is the target."""
    cx, cy = (image_size[0] - 1) / 2.0, (image_size[1] - 1) / 2.0
    return (region.centroid[0] - cx) ** 2 + (region.centroid[1] - cy) ** 2


def centre_rank(region: Region, image_size: Tuple[int, int]) -> Tuple[int, float]:
    """Improved mode's sort key for "nearest the image centre": a region that covers the centre
    comes first (0, else 1), then the squared distance of its centroid from the centre.

    The object that the camera is pointed at covers the centre. A large object or a crescent
    that does has its centroid farther away than a small blob beside it; paper mode keeps the
    centroid alone (:func:`select_target`), and so do the parts of touching objects
    (:mod:`fastorient.vision.parts`: the one whose centroid is nearest).
    """
    first = 0 if covers_centre(region, image_size) else 1
    return (first, centroid_distance(region, image_size))


def covers_centre(region: Region, image_size: Tuple[int, int]) -> bool:
    """Whether ``region``'s contour holds the image centre (a region without one never does)."""
    cx, cy = (image_size[0] - 1) / 2.0, (image_size[1] - 1) / 2.0
    x, y, w, h = region.bbox
    return (region.contour is not None and x <= cx <= x + w and y <= cy <= y + h
            and cv2.pointPolygonTest(region.contour, (cx, cy), False) >= 0)


def cut_by_border(region: Region, image_size: Tuple[int, int]) -> bool:
    """Whether ``region``'s bounding box reaches an edge of the image."""
    x, y, w, h = region.bbox
    return x <= 0 or y <= 0 or x + w >= image_size[0] or y + h >= image_size[1]
