"""control_msgs' GripperCommand message and action, as built in the workspace (vendor/control_msgs)
or installed on the system: the md5sums must be upstream's, or a real gripper driver's action
client and our server would not talk (actionlib compares them on connection)."""
import pytest

msg = pytest.importorskip("control_msgs.msg",
                          reason="control_msgs not built or devel space not sourced (make test does both)")

#: ros-controls/control_msgs 1.5.x (melodic/noetic), as every generated copy of them publishes.
UPSTREAM_MD5 = {
    "GripperCommand": "680acaff79486f017132a7f198d40f08",
    "GripperCommandAction": "950b2a6ebe831f5d4f4ceaba3d8be01e",
    "GripperCommandGoal": "86fd82f4ddc48a4cb6856cfa69217e43",
    "GripperCommandResult": "e4cbff56d3562bcf113da5a5adeef91f",
    "GripperCommandFeedback": "e4cbff56d3562bcf113da5a5adeef91f",
    "GripperCommandActionGoal": "aa581f648a35ed681db2ec0bf7a82bea",
    "GripperCommandActionResult": "143702cb2df0f163c5283cedc5efc6b6",
}

STATE_FIELDS = (["position", "effort", "stalled", "reached_goal"], ["float64", "float64", "bool", "bool"])


@pytest.mark.parametrize("name", sorted(UPSTREAM_MD5))
def test_md5sums_are_upstream(name):
    cls = getattr(msg, name)
    assert cls._md5sum == UPSTREAM_MD5[name]
    assert cls._type == f"control_msgs/{name}"


@pytest.mark.parametrize("name, fields", [
    ("GripperCommand", (["position", "max_effort"], ["float64", "float64"])),
    ("GripperCommandGoal", (["command"], ["control_msgs/GripperCommand"])),
    ("GripperCommandResult", STATE_FIELDS),
    ("GripperCommandFeedback", STATE_FIELDS),
    ("GripperCommandAction", (["action_goal", "action_result", "action_feedback"],
                              ["control_msgs/GripperCommandActionGoal",
                               "control_msgs/GripperCommandActionResult",
                               "control_msgs/GripperCommandActionFeedback"])),
])
def test_fields(name, fields):
    cls = getattr(msg, name)
    assert (list(cls.__slots__), list(cls._slot_types)) == (fields[0], fields[1])


def test_goal_round_trips():
    from io import BytesIO
    goal = msg.GripperCommandGoal(command=msg.GripperCommand(position=0.035, max_effort=40.0))
    buf = BytesIO()
    goal.serialize(buf)
    back = msg.GripperCommandGoal().deserialize(buf.getvalue())
    assert (back.command.position, back.command.max_effort) == (0.035, 40.0)
