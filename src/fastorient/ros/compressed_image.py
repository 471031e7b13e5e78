"""sensor_msgs/CompressedImage <-> RGB numpy arrays, as image_transport's compressed plugin has them.

The compressed plugin publishes ``<image>/compressed`` with ``data`` = the encoded bytes and a
``format`` string such as ``"rgb8; jpeg compressed bgr8"`` (the source encoding, the codec and the
encoding that was compressed) or, from older publishers, just ``"jpeg"`` or ``"png"``.
:func:`compressed_to_rgb` decodes JPEG and PNG with ``cv2.imdecode`` into the same HxWx3 uint8 RGB
array :func:`fastorient.ros.image_conversion.image_to_rgb` makes of a raw frame, with the same
refusals: anything wrong raises :class:`~fastorient.ros.image_conversion.ImageRejected` with the
reason, never another exception:

- data that is empty, or neither JPEG nor PNG (the codec is read from the data's signature, so a
  mislabelled ``format`` does not matter), or that OpenCV cannot decode;
- ``compressedDepth`` (16/32-bit depth maps) and a ``format`` whose source encoding the raw path
  refuses (``mono8``, ``rgb16``, ``rgba8``, ...; the same messages);
- a decoded image that is grey, has alpha or 16-bit samples;
- more than ``max_pixels`` pixels: the size is read from the JPEG or PNG header *before* decoding,
  so a small message that claims a huge image is refused without allocating it.

:func:`rgb_to_compressed` encodes an RGB array the way the compressed plugin does (BGR samples,
``"<encoding>; jpeg compressed bgr8"``). No rospy here: unit-tested without a master.
"""
import struct

import cv2
import numpy as np

from fastorient.ros.image_conversion import (DEFAULT_MAX_PIXELS, SUPPORTED_ENCODINGS, ImageRejected,
                                             _as_bytes, _reject_unsupported)

#: Codecs decoded and encoded (image_transport's compressed plugin: jpeg and png).
CODECS = ("jpeg", "png")
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_JPEG_SOI = b"\xff\xd8"
# JPEG start-of-frame markers (baseline, progressive, lossless, ...; not DHT/JPG/DAC).
_SOF = {0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF}


def source_encoding(fmt):
    """The source encoding named by a compressed ``format`` string ("" if it names none).

    Raises:
        ImageRejected: a compressedDepth format, or a source encoding the raw path refuses.
    """
    fmt = fmt if isinstance(fmt, str) else str(fmt)
    if "compresseddepth" in fmt.lower().replace(" ", ""):
        raise ImageRejected(f"compressedDepth images are not supported (format {fmt!r}); "
                            "publish a colour image (jpeg or png)")
    if ";" not in fmt:
        return ""  # "jpeg", "png" or "": an older publisher, the data decides
    enc = fmt.split(";", 1)[0].strip()
    if enc and enc not in SUPPORTED_ENCODINGS:
        _reject_unsupported(enc)
    return enc


def _jpeg_size(buf):
    """(width, height) from a JPEG's start-of-frame segment, or None if there is none."""
    i, n = 2, len(buf)
    while i + 4 <= n:
        if buf[i] != 0xFF:
            return None
        marker = buf[i + 1]
        if marker == 0xFF:  # fill byte
            i += 1
            continue
        if marker in (0x01, 0xD8) or 0xD0 <= marker <= 0xD7:  # no length field
            i += 2
            continue
        if marker in (0xD9, 0xDA):  # end of image / start of scan before any frame header
            return None
        length = struct.unpack(">H", buf[i + 2:i + 4])[0]
        if marker in _SOF:
            if i + 9 > n or length < 7:
                return None
            height, width = struct.unpack(">HH", buf[i + 5:i + 9])
            return width, height
        i += 2 + length
    return None


def image_size(data):
    """(codec, width, height) from the header of JPEG or PNG bytes, without decoding.

    Raises:
        ImageRejected: empty data, or data that is neither a JPEG nor a PNG with a readable size.
    """
    buf = bytes(data)
    if not buf:
        raise ImageRejected("compressed image with no data")
    if buf.startswith(_PNG_SIGNATURE):
        if len(buf) < 24 or buf[12:16] != b"IHDR":
            raise ImageRejected("PNG data without an IHDR header (truncated or corrupt)")
        width, height = struct.unpack(">II", buf[16:24])
        return "png", width, height
    if buf.startswith(_JPEG_SOI):
        size = _jpeg_size(buf)
        if size is None:
            raise ImageRejected("JPEG data without a readable frame header (truncated or corrupt)")
        return ("jpeg",) + size
    raise ImageRejected(f"compressed data is neither JPEG nor PNG (starts with {buf[:8].hex()})")


def compressed_to_rgb(msg, max_pixels=DEFAULT_MAX_PIXELS):
    """Decode a sensor_msgs/CompressedImage (JPEG or PNG) into a new HxWx3 uint8 RGB array.

    Args:
        msg: a sensor_msgs/CompressedImage (or anything with ``format`` and ``data``).
        max_pixels: the largest width * height accepted (checked before decoding).

    Returns:
        A C-contiguous, writable HxWx3 uint8 array in RGB order.

    Raises:
        ImageRejected: the reason (format, size, or what the decoder said).
    """
    source_encoding(msg.format)
    flat = _as_bytes(msg.data)
    codec, width, height = image_size(flat)
    if width <= 0 or height <= 0:
        raise ImageRejected(f"zero-size {codec} image ({width}x{height})")
    if width * height > max_pixels:
        raise ImageRejected(f"{codec} image of {width}x{height} = {width * height} pixels is larger "
                            f"than the limit of {max_pixels} (parameter ~max_pixels)")
    try:
        img = cv2.imdecode(flat, cv2.IMREAD_UNCHANGED)
    except cv2.error as err:
        raise ImageRejected(f"{codec} data cannot be decoded: {str(err).strip()}") from None
    if img is None:
        raise ImageRejected(f"{codec} data cannot be decoded (corrupt or truncated)")
    if img.dtype != np.uint8:
        raise ImageRejected(f"{codec} image has {img.dtype} samples; only 8-bit colour is supported")
    channels = 1 if img.ndim == 2 else img.shape[2]
    if channels == 1:
        raise ImageRejected(f"single-channel {codec} image: FastOrient segments by colour "
                            "saturation, which a grey frame lacks")
    if channels != 3:
        raise ImageRejected(f"{channels}-channel {codec} image; publish colour without alpha")
    if img.shape[0] * img.shape[1] > max_pixels:  # the header lied about the size
        raise ImageRejected(f"decoded {codec} image is larger than the limit of {max_pixels} pixels")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)  # imdecode gives BGR, as the plugin compressed it


def rgb_to_compressed(rgb, header=None, codec="jpeg", quality=80, png_level=9, encoding="rgb8"):
    """Encode an HxWx3 uint8 RGB array as image_transport's compressed plugin would.

    Args:
        rgb: HxWx3 uint8 array in RGB order.
        header: std_msgs/Header to copy, or None.
        codec: "jpeg" or "png".
        quality: JPEG quality 1..100 (the plugin's default is 80).
        png_level: PNG compression level 0..9 (the plugin's default is 9).
        encoding: the raw encoding the camera publishes (named first in ``format``).

    Returns:
        sensor_msgs/CompressedImage with format ``"<encoding>; <codec> compressed bgr8"``.

    Raises:
        ValueError: a bad array, codec, encoding or level.
    """
    from sensor_msgs.msg import CompressedImage  # the decoder above needs no ROS messages

    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"expected an HxWx3 uint8 RGB array, got {rgb.dtype} {rgb.shape}")
    if encoding not in SUPPORTED_ENCODINGS:
        raise ValueError(f"encoding must be one of {SUPPORTED_ENCODINGS}, got {encoding!r}")
    if codec == "jpeg":
        if not 1 <= int(quality) <= 100:
            raise ValueError(f"JPEG quality must be in 1..100, got {quality}")
        ext, flags = ".jpg", [cv2.IMWRITE_JPEG_QUALITY, int(quality)]
    elif codec == "png":
        if not 0 <= int(png_level) <= 9:
            raise ValueError(f"PNG level must be in 0..9, got {png_level}")
        ext, flags = ".png", [cv2.IMWRITE_PNG_COMPRESSION, int(png_level)]
    else:
        raise ValueError(f"codec must be one of {CODECS}, got {codec!r}")
    ok, buf = cv2.imencode(ext, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), flags)
    if not ok:
        raise ValueError(f"OpenCV could not encode a {rgb.shape} image as {codec}")
    msg = CompressedImage()
    if header is not None:
        msg.header = header
    msg.format = f"{encoding}; {codec} compressed bgr8"
    msg.data = buf.tobytes()
    return msg


#: image_transport's transport names (its ``~image_transport`` parameter), and the decoder of each.
TRANSPORTS = ("raw", "compressed")


def decoder_for(transport):
    """``f(msg, max_pixels) -> RGB array`` for ``"raw"`` (sensor_msgs/Image) or ``"compressed"``."""
    from fastorient.ros.image_conversion import image_to_rgb

    if transport not in TRANSPORTS:
        raise ValueError(f"image transport must be one of {', '.join(TRANSPORTS)}, got {transport!r}")
    return image_to_rgb if transport == "raw" else compressed_to_rgb
