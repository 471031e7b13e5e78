"""config/sim.yaml names only real parameters, and the defaults it shows are the code's."""
import os
import re

import pytest
import yaml

pytest.importorskip("rospy")
pytest.importorskip("fastorient.msg", reason="messages not built or devel space not sourced (make test does both)")

from fastorient.ros import grasp_supervisor_node, sim_node, supervisor_params  # noqa: E402

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "sim.yaml")
ENTRY = re.compile(r"^  (?:# )?(\w+): ([^#\s][^#]*?)\s*(?:#.*)?$")


def _entries():
    """(section, key, value) of every entry, commented out or not."""
    section, out = None, []
    for line in open(CONFIG):
        if re.match(r"^\w+:\s*$", line):
            section = line.split(":")[0]
        m = ENTRY.match(line.rstrip("\n"))
        if m and section:
            out.append((section, m.group(1), yaml.safe_load(m.group(2))))
    return out


def _defaults(section):
    if section == "sim_node":
        params = sim_node.PARAMS
    else:
        params = {**supervisor_params.defaults(), **grasp_supervisor_node.NODE_PARAMS}
    # node_params.Param specs carry their default; plain dicts are the defaults themselves.
    return {k: getattr(v, "default", v) for k, v in params.items()}


def test_sim_yaml_loads_into_the_two_nodes():
    data = yaml.safe_load(open(CONFIG))
    assert set(data) == {"sim_node", "grasp_supervisor"}


def test_every_entry_is_a_parameter_with_its_default():
    entries = _entries()
    assert len(entries) > 20
    for section, key, value in entries:
        defaults = _defaults(section)
        assert key in defaults, f"config/sim.yaml: {section}/{key} is not a parameter"
        assert value == pytest.approx(defaults[key]) if isinstance(value, float) else value == defaults[key], \
            f"config/sim.yaml: {section}/{key} shows {value!r}, the code's default is {defaults[key]!r}"


def test_every_sim_node_parameter_is_listed():
    listed = {key for section, key, _ in _entries() if section == "sim_node"}
    assert listed == set(sim_node.PARAMS), f"config/sim.yaml misses {set(sim_node.PARAMS) - listed}"
