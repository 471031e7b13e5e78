# fastorient: set-up, build, demo, tests and benchmarks.
#
#   make demo    the main job (runs `make setup` first)
#   make test    unit tests and rostests (runs `make setup` first)
#   make bench, make bench-ros, make evaluate, make holdout, make pictures: figures
#   make bench-teleop   a scripted user, automatic wrist control on vs off (50 seeded scenes)
#   make bench-gaze   gaze teleoperation: 50 seeded scenes of 2-3 objects, the simulated user looks at one
#   make pixel-model   train the learned cue's pixel model on the tuning pool (src/fastorient/vision/pixel_model.npz)
#   make target-net   train the learned target's network on the tuning pool (src/fastorient/vision/target_net.onnx; needs pip install -e .[train])
#   make holdout TARGET_NET=FILE.onnx   the held-out figures with another network for the learned target
#   make fuzz    10,000 malformed and adversarial images through a running fastorient_node
#   make check-install   a new catkin workspace with /usr/bin/python3, its install space run
#   make check-multi-machine   the two-computer recipe on two loopback addresses
#
# `make setup` is idempotent: Debian packages (apt, sudo when not root), the virtual
# environment .venv/ (from /usr/bin/python3 with --system-site-packages), and a catkin build in
# build/ (ignored by git).
# A second run with nothing to do takes seconds.

SHELL := /bin/bash
.DEFAULT_GOAL := help
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
WS := $(ROOT)/build
STAMPS := $(ROOT)/.stamps
SYSPY := /usr/bin/python3
OUT ?= $(ROOT)/out
# another ONNX file for the learned target in `make holdout` (empty: the shipped one)
TARGET_NET ?=
NET_ARG = $(if $(TARGET_NET),--target-net $(TARGET_NET))

# Debian's ROS 1, ViSP and the build tools (same names on Debian 12 and 13).
APT_PACKAGES := ros-core ros-core-dev python3-rospy python3-roslaunch python3-rostest rosbash \
  catkin python3-catkin-pkg python3-sensor-msgs python3-std-msgs python3-geometry-msgs \
  python3-actionlib python3-actionlib-msgs ros-actionlib-msgs python3-tf2-ros \
  python3-tf2-msgs python3-rosbag python3-dynamic-reconfigure \
  libdynamic-reconfigure-config-init-mutex-dev ros-message-generation ros-sensor-msgs \
  ros-geometry-msgs ros-std-msgs ros-std-srvs python3-std-srvs libvisp-dev pybind11-dev \
  python3-dev python3-venv build-essential cmake libegl1 libgl1-mesa-dri ros-robot-state-publisher

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
# Run a command inside the built devel space (which also puts .venv/bin first on PATH).
IN_ROS := source $(WS)/devel/setup.bash && export ROS_HOME=$${ROS_HOME:-$(WS)/ros_home} &&

CATKIN_INPUTS := CMakeLists.txt package.xml setup.py $(wildcard msg/* srv/* action/* cfg/* \
  src/visp_servo/* scripts/* cmake/env-hooks/* test/rostest/*.test vendor/*/* vendor/*/msg/* \
  vendor/*/action/*)
# control_msgs (the GripperCommand action) is not packaged by Debian: vendor/control_msgs is built
# in the workspace unless the system has it (a clean environment, so that this workspace's own
# devel space cannot answer for the system).
SYSTEM_CONTROL_MSGS = $(shell env -i $(SYSPY) -c 'import control_msgs.msg' >/dev/null 2>&1 && echo yes)

.PHONY: help setup apt venv build demo test check-install check-multi-machine test-unit test-ros bench bench-ros bench-teleop bench-gaze evaluate holdout pixel-model target-net pictures fuzz clean

help:
	@sed -n 's/^#   //p' $(lastword $(MAKEFILE_LIST))

setup: $(STAMPS)/apt $(STAMPS)/venv $(WS)/.built

apt: $(STAMPS)/apt
$(STAMPS)/apt: Makefile
	@mkdir -p $(STAMPS)
	@if dpkg-query -W -f='$${Status}\n' $(APT_PACKAGES) 2>/dev/null | grep -vq 'install ok installed' \
	    || [ "$$(dpkg-query -W -f='$${Status}\n' $(APT_PACKAGES) 2>/dev/null | wc -l)" -ne $(words $(APT_PACKAGES)) ]; then \
	  echo "== installing Debian packages (ROS 1, ViSP, build tools)"; \
	  $(SUDO) apt-get update && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y --no-install-recommends $(APT_PACKAGES); \
	else echo "== Debian packages already installed"; fi
	@touch $@

venv: $(STAMPS)/venv
$(STAMPS)/venv: $(STAMPS)/apt requirements.txt requirements-test.txt setup.py
	@mkdir -p $(STAMPS)
	@[ -x $(PY) ] || $(SYSPY) -m venv --system-site-packages $(VENV)
	@# pybullet has no wheel for Python 3.13: pip compiles it, and GCC 14 (Debian 13) makes an
	@# incompatible pointer type an error in its numpy code; a warning is what it was before.
	flock $(STAMPS)/venv.lock env CFLAGS="$${CFLAGS:-} -Wno-error=incompatible-pointer-types" \
	  $(PY) -m pip install --disable-pip-version-check -q -r requirements.txt -r requirements-test.txt
	flock $(STAMPS)/venv.lock $(PY) -m pip install --disable-pip-version-check -q --no-build-isolation --no-deps -e .
	@touch $@

build: $(WS)/.built
$(WS)/.built: $(STAMPS)/venv $(CATKIN_INPUTS)
	@# The source space is a folder of links to the repository's top-level entries (all but
	@# build/): a link to the whole repository would be a loop that rosrun's `find -L` reports.
	@[ ! -L $(WS)/src/fastorient ] || rm $(WS)/src/fastorient
	@mkdir -p $(WS)/src/fastorient
	@# vendor/ holds other catkin packages: each gets its own link next to fastorient (below),
	@# never one inside it (catkin would find it twice).
	@cd $(WS)/src/fastorient && find . -maxdepth 1 -xtype l -delete && rm -f vendor && \
	  for f in $(ROOT)/* $(VENV); do n=$${f##*/}; case "$$n" in build|vendor) ;; *) ln -sfn "$$f" "$$n";; esac; done
	@if [ -n "$(SYSTEM_CONTROL_MSGS)" ]; then rm -f $(WS)/src/control_msgs; \
	  else ln -sfn $(ROOT)/vendor/control_msgs $(WS)/src/control_msgs; fi
	cd $(WS) && flock $(STAMPS)/build.lock env PATH=$(VENV)/bin:$$PATH catkin_make --force-cmake \
	  -DPYTHON_EXECUTABLE=$(PY) -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON > $(WS)/build.log 2>&1 \
	  || { tail -n 60 $(WS)/build.log; exit 1; }
	@touch $@

demo: setup
	$(IN_ROS) fastorient-demo --out $(OUT)/demo

test: setup test-unit test-ros

test-unit: setup
	$(IN_ROS) python -m pytest -q test/unit

test-ros: setup
	$(IN_ROS) bash test/run_rostests.sh

bench: setup
	$(IN_ROS) python bench/bench_detect.py

bench-ros: setup
	$(IN_ROS) python bench/bench_ros.py

# Scripted users on the simulator without ROS, automatic wrist control on and off (~10 min on 2 cores).
bench-teleop: setup
	$(IN_ROS) python bench/bench_teleop.py --n 50 --jobs 2 --out $(OUT)/bench_teleop

# Gaze teleoperation in lock-step without ROS: Pupil's network API over loopback, fixations, reach, grasp.
bench-gaze: setup
	$(IN_ROS) python bench/bench_gaze.py --trials 50 --out $(OUT)/bench_gaze.json

# The paper's evaluation, simulated: 6 setups x 26 objects x 10 reaches and the 750-grasp test,
# both modes, all cores (resumes after a kill; --quick for a few minutes' subset).
evaluate: setup
	$(IN_ROS) fastorient-evaluate --out $(OUT)/evaluate

# Crashes, found=true on garbage and the node's memory under malformed input (issue 13).
fuzz: setup
	$(IN_ROS) python bench/fuzz_node.py

# FastOrient on generated scenes it was not tuned on (other shapes, textured floors, 60 deg views).
holdout: setup
	$(IN_ROS) python bench/holdout_check.py $(NET_ARG)
	$(IN_ROS) python bench/compare_modes.py $(NET_ARG)
	$(IN_ROS) python bench/holdout.py --pool holdout --mode both --n-per-class 60 --workers 2 --out $(OUT)/holdout --cache $(OUT)/holdout/cache $(NET_ARG)

# The learned cue's model: the tuning pool at seed 1 (rendered into OUT/pixel_training) and
# generated scenes; about 10 minutes on 2 cores. The held-out pool is never read.
pixel-model: setup
	$(IN_ROS) python bench/train_pixel_model.py --cache $(OUT)/pixel_training --workers 2

target-net: setup
	$(IN_ROS) python bench/train_target_net.py --cache $(OUT)/net_training --workers 2

pictures: setup
	$(IN_ROS) python -m fastorient.cli.pictures --out docs/images

# The ROS developer's route (no .venv): the committed HEAD in a new workspace, built and installed
# with Debian's python3 (needs python3-numpy and python3-opencv), fastorient.launch from install/.
check-install: $(STAMPS)/apt
	$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3-numpy python3-opencv
	bash test/install_check.sh

check-multi-machine: setup
	bash test/multi_machine_check.sh

clean:
	rm -rf $(WS) $(STAMPS) $(OUT)
