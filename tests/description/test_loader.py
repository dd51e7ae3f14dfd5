"""Loading descriptions: safe XML, xacro arguments, package:// resolution, malformed trees."""

from __future__ import annotations

import pytest

import morphgnn
from morphgnn.description import load_description, resolve_uri
from morphgnn.errors import DescriptionError, RobotSpecError
from tests.conftest import joint, link, quadruped_urdf, urdf


def test_loads_urdf_structure(write):
    desc = load_description(write("quad.urdf", quadruped_urdf()))
    assert desc.root == "base"
    assert len(desc.actuated_joints) == 12
    hip = desc.joint("FL_hip_joint")
    assert hip.parent == "trunk" and hip.axis == (1.0, 0.0, 0.0)
    assert hip.lower == -1.0 and hip.effort == 10.0
    assert desc.transform_to("FL_foot", "trunk")[:3, 3].tolist() == pytest.approx([0.2, 0.13, -0.4])
    assert "<robot" in desc.xml


def test_malformed_xml_names_file(write):
    path = write("bad.urdf", "<robot name='x'><link name='a'></robot>")
    with pytest.raises(DescriptionError, match=r"bad\.urdf: malformed XML"):
        load_description(path)


def test_missing_file():
    with pytest.raises(DescriptionError, match="no such robot description file"):
        load_description("/nonexistent/robot.urdf")


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
]>
<robot name="&lol3;"><link name="a"/></robot>
"""

EXTERNAL_ENTITY = """<?xml version="1.0"?>
<!DOCTYPE robot [ <!ENTITY xxe SYSTEM "file:///etc/passwd"> ]>
<robot name="x"><link name="&xxe;"/></robot>
"""


@pytest.mark.parametrize("text", [BILLION_LAUGHS, EXTERNAL_ENTITY], ids=["bomb", "external"])
def test_entities_are_rejected(write, text):
    with pytest.raises(DescriptionError, match="DOCTYPE"):
        load_description(write("evil.urdf", text))


def test_xacro_with_entities_is_rejected_before_expansion(write):
    text = EXTERNAL_ENTITY.replace('<robot name="x">',
                                   '<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">')
    with pytest.raises(DescriptionError, match="DOCTYPE"):
        load_description(write("evil.urdf.xacro", text))


def test_not_a_robot(write):
    with pytest.raises(DescriptionError, match=r"root element is <sdf>"):
        load_description(write("x.urdf", "<sdf version='1.6'/>"))


def test_joint_names_missing_link(write):
    text = urdf(link("base") + joint("j1", "base", "arm_lnk"))
    with pytest.raises(DescriptionError, match=r"joint 'j1' names child link 'arm_lnk'"):
        load_description(write("x.urdf", text))


def test_link_with_two_parents(write):
    text = urdf(link("base") + link("a") + link("b") + joint("j1", "base", "a")
                + joint("j2", "base", "b") + joint("j3", "a", "b"))
    with pytest.raises(DescriptionError, match=r"link 'b' has two parents \(joints 'j2' and 'j3'\)"):
        load_description(write("x.urdf", text))


def test_loop_is_rejected(write):
    # base is a root; a -> b -> a is a loop unreachable from it (and b has one parent each).
    text = urdf(link("base") + link("a") + link("b") + joint("j1", "a", "b") + joint("j2", "b", "a"))
    with pytest.raises(DescriptionError, match=r"not reachable from the root 'base'|not one connected tree"):
        load_description(write("x.urdf", text))


def test_all_links_in_a_loop(write):
    text = urdf(link("a") + link("b") + joint("j1", "a", "b") + joint("j2", "b", "a"))
    with pytest.raises(DescriptionError, match="no root link"):
        load_description(write("x.urdf", text))


def test_several_problems_are_reported_at_once(write):
    text = urdf(link("base") + joint("j1", "base", "nope1") + joint("j2", "base", "nope2"))
    with pytest.raises(DescriptionError) as info:
        load_description(write("x.urdf", text))
    assert "nope1" in str(info.value) and "nope2" in str(info.value)


def test_no_actuated_joint(write):
    text = urdf(link("base") + link("a") + joint("j1", "base", "a", kind="fixed"))
    with pytest.raises(DescriptionError, match="no actuated joint"):
        morphgnn.load_robot(write("x.urdf", text))


XACRO = """<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="links" default="2"/>
  <xacro:arg name="lower_length" default="0.3"/>
  <xacro:property name="n" value="$(arg links)"/>
  <xacro:include filename="parts.xacro"/>
  <link name="base"/>
  <xacro:segment i="1" parent="base"/>
  <xacro:if value="${n >= 2}"><xacro:segment i="2" parent="l1"/></xacro:if>
  <xacro:if value="${n >= 3}"><xacro:segment i="3" parent="l2"/></xacro:if>
</robot>
"""

PARTS = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="segment" params="i parent">
    <joint name="j${i}" type="revolute"><parent link="${parent}"/><child link="l${i}"/>
      <origin xyz="0 0 $(arg lower_length)"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <link name="l${i}"/>
  </xacro:macro>
</robot>
"""


def test_xacro_arguments(write):
    path = write("arm.urdf.xacro", XACRO)
    write("parts.xacro", PARTS)
    assert len(load_description(path).actuated_joints) == 2
    desc = load_description(path, {"links": 3, "lower_length": "0.5"})
    assert len(desc.actuated_joints) == 3
    assert desc.joint("j3").transform()[2, 3] == pytest.approx(0.5)


def test_unknown_xacro_argument_names_closest(write):
    path = write("arm.urdf.xacro", XACRO)
    write("parts.xacro", PARTS)
    with pytest.raises(DescriptionError, match=r"unknown xacro argument 'link' \(closest: links\)"):
        load_description(path, {"link": 3})


def test_xacro_failure_is_one_line(write):
    path = write("arm.urdf.xacro", XACRO.replace("parts.xacro", "missing.xacro"))
    with pytest.raises(DescriptionError, match=r"arm\.urdf\.xacro: xacro failed") as info:
        load_description(path)
    assert "\n" not in str(info.value)


def test_xacro_args_for_plain_urdf(write):
    with pytest.raises(DescriptionError, match="plain URDF"):
        load_description(write("q.urdf", quadruped_urdf()), {"x": 1})


def test_package_uri_resolution(tmp_path, monkeypatch):
    pkg = tmp_path / "my_robot_description" / "urdf"
    pkg.mkdir(parents=True)
    (pkg / "r.urdf").write_text(quadruped_urdf())
    uri = "package://my_robot_description/urdf/r.urdf"
    assert resolve_uri(uri, [tmp_path]) == pkg / "r.urdf"
    with pytest.raises(DescriptionError, match="package 'my_robot_description' has no file"):
        resolve_uri(uri)
    monkeypatch.setenv("MORPHGNN_ROBOT_PATH", str(tmp_path))
    assert resolve_uri(uri) == pkg / "r.urdf"
    # example-robot-data and the project's own robots/ folder are searched by default
    assert resolve_uri("package://a1_description/urdf/a1.urdf").name == "a1.urdf"
    assert resolve_uri(
        "package://mini_cheetah_description/urdf/mini_cheetah.urdf.xacro"
    ).name == "mini_cheetah.urdf.xacro"


def test_spec_names_missing_foot(write):
    path = write("q.urdf", quadruped_urdf())
    spec = morphgnn.RobotSpec(name="q", description=str(path), feet=("FL_foot", "FR_feet"))
    with pytest.raises(RobotSpecError, match=r"foot 'FR_feet' is not a link of .*\(closest: FR_foot\)"):
        morphgnn.load_robot(spec)


def test_spec_yaml_errors(write):
    path = write("spec.yaml", "name: q\ndescriptoin: q.urdf\n")
    with pytest.raises(RobotSpecError, match=r"unknown field 'descriptoin' \(closest: description\)"):
        morphgnn.RobotSpec.from_yaml(path)
    path = write("spec2.yaml", "name: q\ndescription: q.urdf\nfeet: [a, b]\nlegs: [x]\n")
    with pytest.raises(RobotSpecError, match="one leg per foot"):
        morphgnn.RobotSpec.from_yaml(path)


def test_spec_yaml_resolves_relative_description(write):
    write("descr/q.urdf", quadruped_urdf())
    path = write("spec.yaml", "name: q\nkind: quadruped\ndescription: descr/q.urdf\nbase: trunk\n")
    robot = morphgnn.load_robot(path)
    assert robot.base == "trunk" and len(robot.feet) == 4
