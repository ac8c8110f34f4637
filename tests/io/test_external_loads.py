"""ExternalLoads XML: files OpenSim writes are read right, files we write OpenSim reads."""

import opensim as osim
import pytest

from hipexo.errors import InputError
from hipexo.io.external_loads import (
    ExternalForceSpec,
    ExternalLoadsSpec,
    read_external_loads,
    write_external_loads,
)


def _opensim_file(path, bodies=("calcn_r", "calcn_l"), ids=("ground_force_v", "1_ground_force_v")):
    loads = osim.ExternalLoads()
    for name, body, fid in zip(("right", "left"), bodies, ids, strict=True):
        force = osim.ExternalForce()
        force.setName(name)
        force.set_applied_to_body(body)
        force.set_force_expressed_in_body("ground")
        force.set_point_expressed_in_body("ground")
        force.set_force_identifier(fid)
        force.set_point_identifier(fid.replace("_v", "_p"))
        force.set_torque_identifier(fid.replace("force_v", "torque_"))
        loads.cloneAndAppend(force)
    loads.setDataFileName("grf.mot")
    loads.printToXML(str(path))
    return path


def test_reads_the_file_opensim_writes(tmp_path):
    spec = read_external_loads(_opensim_file(tmp_path / "el.xml"))
    assert spec.datafile == "grf.mot"
    assert spec.leg_force_identifiers() == {"r": ["ground_force_v"], "l": ["1_ground_force_v"]}
    assert spec.forces[1].point_identifier == "1_ground_force_p"


def test_opensim_reads_the_file_we_write(tmp_path):
    spec = ExternalLoadsSpec(
        forces=(ExternalForceSpec("right", "calcn_r", "R_v", "R_p", "R_t"),
                ExternalForceSpec("left", "calcn_l", "L_v", "L_p", "L_t")),
        datafile="grf.mot",
    )
    path = write_external_loads(tmp_path / "ours.xml", spec)
    loads = osim.ExternalLoads(str(path), True)
    assert loads.getSize() == 2
    got = {loads.get(i).get_applied_to_body(): loads.get(i).get_force_identifier() for i in range(2)}
    assert got == {"calcn_r": "R_v", "calcn_l": "L_v"}
    assert loads.getDataFileName() == "grf.mot"
    assert read_external_loads(path) == spec


def test_several_forces_on_one_foot_are_listed():
    spec = ExternalLoadsSpec(forces=(ExternalForceSpec("a", "calcn_r", "A"), ExternalForceSpec("b", "calcn_r", "B"),
                                     ExternalForceSpec("c", "calcn_l", "C")))
    assert spec.leg_force_identifiers() == {"r": ["A", "B"], "l": ["C"]}


@pytest.mark.parametrize(
    "text, message",
    [
        ("<OpenSimDocument><ExternalLoads><objects>", "not valid XML"),
        ("<OpenSimDocument><Model/></OpenSimDocument>", "no <ExternalLoads>"),
        ("<ExternalLoads><objects/></ExternalLoads>", "no ExternalForce"),
        ("<ExternalLoads><objects><ExternalForce name='x'><applied_to_body>calcn_r</applied_to_body>"
         "</ExternalForce></objects></ExternalLoads>", "lacks force_identifier"),
    ],
)
def test_malformed_xml(tmp_path, text, message):
    path = tmp_path / "bad.xml"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        read_external_loads(path)


def test_a_missing_leg_or_a_local_frame_is_an_input_error(tmp_path):
    spec = read_external_loads(_opensim_file(tmp_path / "one.xml", bodies=("calcn_r", "toes_l")))
    with pytest.raises(InputError, match="no force to calcn_l"):
        spec.leg_force_identifiers()
    local = ExternalLoadsSpec(forces=(ExternalForceSpec("a", "calcn_r", "A", force_expressed_in_body="calcn_r"),
                                      ExternalForceSpec("b", "calcn_l", "B")))
    with pytest.raises(InputError, match="ground-frame"):
        local.leg_force_identifiers()
    with pytest.raises(InputError, match="no such file"):
        read_external_loads(tmp_path / "none.xml")
