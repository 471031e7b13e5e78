"""launch_xml/: the nodes that can safely come back have a documented respawn arg (issue 13)."""
import glob
import os
import re
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
LAUNCH = sorted(glob.glob(os.path.join(ROOT, "launch_xml", "*.launch")))
#: Node types that hold no state a restart would lose (servo_node comes back disabled, the grasp
#: supervisor idle).
RESTARTABLE = {"camera_node", "fastorient_node", "servo_node", "grasp_supervisor"}


def nodes_and_args(path):
    root = ET.parse(path).getroot()
    args = {a.get("name"): a for a in root.iter("arg") if a.get("value") is None}
    return [n for n in root.iter("node") if n.get("pkg") == "fastorient"], args


@pytest.mark.parametrize("path", LAUNCH, ids=os.path.basename)
def test_restartable_nodes_respawn_from_a_documented_arg(path):
    nodes, args = nodes_and_args(path)
    for node in nodes:
        if node.get("type") not in RESTARTABLE:
            continue
        for attr in ("respawn", "respawn_delay"):
            m = re.fullmatch(r"\$\(arg (\w+)\)", node.get(attr, ""))
            assert m, f"{os.path.basename(path)}: {node.get('name')} has no {attr}=\"$(arg ...)\""
            assert m.group(1) in args and args[m.group(1)].get("doc"), \
                f"{os.path.basename(path)}: arg {m.group(1)} is not a documented arg"


def test_every_restartable_node_appears_with_its_respawn_somewhere():
    seen = set()
    for path in LAUNCH:
        for node in nodes_and_args(path)[0]:
            if node.get("respawn"):
                seen.add(node.get("type"))
    assert RESTARTABLE <= seen


def test_sim_node_is_required_only_through_an_arg():
    path = os.path.join(ROOT, "launch_xml", "bringup_sim.launch")
    nodes, args = nodes_and_args(path)
    sim = [n for n in nodes if n.get("type") == "sim_node"][0]
    assert sim.get("required") == "$(arg sim_required)" and args["sim_required"].get("default") == "true"
