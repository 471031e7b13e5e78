"""cmake/env-hooks/50.fastorient.sh.in: the nodes listen on loopback unless the user chose a network."""
import os
import pathlib
import subprocess

import pytest

HOOK = pathlib.Path(__file__).resolve().parents[2] / "cmake" / "env-hooks" / "50.fastorient.sh.in"


def hostname_after_hook(tmp_path, **env):
    hook = tmp_path / "hook.sh"
    hook.write_text(HOOK.read_text().replace("@PROJECT_SOURCE_DIR@", str(tmp_path)))
    clean = {"PATH": os.environ["PATH"], **{k: v for k, v in env.items() if v is not None}}
    out = subprocess.run(["sh", "-c", f'. "{hook}"; printf "%s|%s" "${{ROS_HOSTNAME-unset}}" "${{ROS_IP-unset}}"'],
                         env=clean, capture_output=True, text=True, check=True)
    return tuple(out.stdout.split("|"))


@pytest.mark.parametrize("master", [None, "http://localhost:11311", "http://localhost:11311/",
                                    "http://127.0.0.1:11311", "http://127.0.1.1:11311/", "http://[::1]:11311"])
def test_loopback_by_default(tmp_path, master):
    assert hostname_after_hook(tmp_path, ROS_MASTER_URI=master) == ("localhost", "unset")


@pytest.mark.parametrize("env", [
    {"ROS_IP": "192.168.1.20"},
    {"ROS_HOSTNAME": "robot.lan"},
    {"ROS_IP": "10.0.0.2", "ROS_MASTER_URI": "http://localhost:11311"},
])
def test_a_user_choice_is_kept(tmp_path, env):
    got = hostname_after_hook(tmp_path, **env)
    assert got == (env.get("ROS_HOSTNAME", "unset"), env.get("ROS_IP", "unset"))


@pytest.mark.parametrize("master", ["http://robot-pc:11311", "http://192.168.1.5:11311/",
                                    "http://localhostess:11311"])
def test_a_remote_master_leaves_the_network_to_the_user(tmp_path, master):
    assert hostname_after_hook(tmp_path, ROS_MASTER_URI=master) == ("unset", "unset")


@pytest.mark.parametrize("space,expected", [("True", True), ("False", False)])
def test_the_venv_goes_on_path_in_the_devel_space_only(tmp_path, space, expected):
    (tmp_path / ".venv" / "bin").mkdir(parents=True)
    hook = tmp_path / "hook.sh"
    hook.write_text(HOOK.read_text().replace("@PROJECT_SOURCE_DIR@", str(tmp_path))
                    .replace("@DEVELSPACE@", space))
    out = subprocess.run(["sh", "-c", f". {hook}; echo $PATH"], capture_output=True, text=True,
                         env={"PATH": "/usr/bin:/bin"}, check=True).stdout
    assert (str(tmp_path / ".venv" / "bin") in out.split(":")[0]) is expected
