"""Python packaging of the fastorient library (src layout).

Used twice: by ``catkin_python_setup()`` (which reads packages and package_dir from it) and by
``pip install -e .`` in the project's virtual environment (which also installs the console
scripts ``fastorient-image`` and ``fastorient-demo``).
"""
from setuptools import find_packages, setup

setup(
    name="fastorient",
    version="0.1.0",
    description="FastOrient: lightweight computer vision for wrist control in assistive grasping",
    packages=find_packages("src"),
    package_dir={"": "src"},
    package_data={"fastorient": ["py.typed", "vision/pixel_model.npz", "vision/target_net.onnx"]},
    python_requires=">=3.11",
    # The library (fastorient.FastOrient, fastorient-image) needs only these; the simulator, the
    # gamepad and the eye tracker are extras. catkin_python_setup() ignores them (package.xml
    # declares the Debian packages), and `make setup` installs the pins of requirements.txt.
    install_requires=["numpy>=1.24", "opencv-python-headless>=4.6"],
    extras_require={
        "sim": ["pybullet>=3.2.5"],
        "joy": ["evdev>=1.6; sys_platform == 'linux'"],
        "gaze": ["pyzmq>=25", "msgpack>=1.0"],
        "eval": ["matplotlib>=3.7", "tqdm>=4.60"],
        "ray": ["ray>=2.9"],
        # make target-net only (the detector runs the network with OpenCV's dnn module); onnx
        # from 1.17 on wants ml_dtypes built for numpy 2, and requirements.txt pins numpy 1.26
        "train": ["torch>=2.1", "onnx>=1.14,<1.17"],
    },
    entry_points={
        "console_scripts": [
            "fastorient-image = fastorient.cli.image:main",
            "fastorient-demo = fastorient.cli.demo:main",
            "fastorient-evaluate = fastorient.cli.evaluate:main",
        ],
    },
)
