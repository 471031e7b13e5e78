"""launch_xml/: every file passes roslaunch-check, and every arg says what it is for."""
import glob
import os
import subprocess
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
LAUNCH = sorted(glob.glob(os.path.join(ROOT, "launch_xml", "*.launch")))
CHECK = "/usr/share/roslaunch/scripts/roslaunch-check"


def test_the_bringups_are_there():
    names = {os.path.basename(p) for p in LAUNCH}
    assert {"bringup_sim.launch", "bringup_ur.launch"} <= names


@pytest.mark.parametrize("path", LAUNCH, ids=os.path.basename)
def test_every_arg_has_a_doc(path):
    undocumented = [a.get("name") for a in ET.parse(path).getroot().iter("arg")
                    if a.get("value") is None and not (a.get("doc") or "").strip()]
    assert undocumented == [], f"{os.path.basename(path)}: args without a doc: {undocumented}"


@pytest.mark.parametrize("path", LAUNCH, ids=os.path.basename)
def test_no_arg_defaults_to_an_empty_string(path):
    # `roslaunch --ros-args` lists an arg whose default is "" under "Required Arguments".
    empty = [a.get("name") for a in ET.parse(path).getroot().iter("arg")
             if a.get("default") is not None and a.get("default").strip() == ""]
    assert empty == [], f"{os.path.basename(path)}: args whose default is '': {empty} (use a word such as none)"


@pytest.mark.skipif(not os.path.exists(CHECK) or "ROS_PACKAGE_PATH" not in os.environ,
                    reason="roslaunch-check or the sourced devel space missing (make test has both)")
@pytest.mark.parametrize("path", LAUNCH, ids=os.path.basename)
def test_roslaunch_check_passes(path, tmp_path):
    env = dict(os.environ, ROS_HOME=str(tmp_path))
    out = subprocess.run(["/usr/bin/python3", CHECK, path], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0 and "passed" in out.stdout, out.stdout + out.stderr
