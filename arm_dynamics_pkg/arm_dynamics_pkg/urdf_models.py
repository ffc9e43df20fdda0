"""URDF text of the arm as simulated: a packaged model or the user's file, payload added.

The payload is a fixed body at the tip link, written into the URDF itself, so the text
published on /robot_description is exactly the mechanism integrated.
"""

import math
import re
import xml.etree.ElementTree as ElementTree
from importlib import resources
from pathlib import Path

from shipsim_common.errors import ConfigurationError

PAYLOAD_LINK = "payload"
MOVABLE_JOINT_TYPES = ("revolute", "prismatic")
# What urdfdom's number parser accepts (no padding, no inf/nan, no '1_0'); Python's float() is laxer.
URDF_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
LIMIT_UNITS = {
    "revolute": {"effort": "N m", "velocity": "rad/s", "lower": "rad", "upper": "rad"},
    "prismatic": {"effort": "N", "velocity": "m/s", "lower": "m", "upper": "m"},
}


def packaged_model_urdf(model):
    """The URDF text of a model shipped in arm_dynamics_pkg/models."""
    return (resources.files("arm_dynamics_pkg") / "models" / f"{model}.urdf").read_text()


def user_urdf(path):
    """The text of the user's URDF file, or ConfigurationError naming `urdf_path`."""
    if not path:
        raise ConfigurationError("parameter 'urdf_path': empty; model 'urdf' needs the path of a URDF file")
    try:
        return Path(path).read_text()
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigurationError(f"parameter 'urdf_path': cannot read {path!r}: {error}") from None


def serial_chain(urdf_text, tip_link):
    """(movable joint names root to tip, tip link) of a serial URDF; ConfigurationError otherwise.

    Refused: invalid XML, a link with two parent joints, branches, joint types other than
    revolute, prismatic and fixed (continuous joints have no speed-safe angle range and
    floating ones are no arm), a tip link that is not in the file, and a revolute or
    prismatic joint anywhere in the file (Pinocchio builds them all) whose <limit> is
    missing or lacks a usable effort, velocity, lower or upper: effort and velocity must be
    finite numbers > 0 (URDF's default 0 would clamp every command to zero or stop the run
    at the first motion), lower and upper finite with lower < upper (the default 0/0 pins
    the joint). Each message is one line naming the joint, the attribute and its value.
    """
    try:
        robot = ElementTree.fromstring(urdf_text)
    except ElementTree.ParseError as error:
        raise ConfigurationError(f"URDF is not valid XML: {error}") from None
    if robot.tag != "robot":
        raise ConfigurationError(f"URDF root element is <{robot.tag}>, not <robot>")
    links = [link.get("name") for link in robot.findall("link")]
    children = {}
    parent_joint = {}
    for joint in robot.findall("joint"):
        name, kind = joint.get("name"), joint.get("type")
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            raise ConfigurationError(f"URDF joint {name!r} lacks a parent or child link")
        if kind not in MOVABLE_JOINT_TYPES + ("fixed",):
            raise ConfigurationError(
                f"URDF joint {name!r} is {kind!r}; supported: revolute, prismatic, fixed"
            )
        if kind in MOVABLE_JOINT_TYPES:
            _check_limits(joint, name, kind)
        child_name = child.get("link")
        if child_name in parent_joint:
            raise ConfigurationError(f"URDF link {child_name!r} has two parent joints")
        parent_joint[child_name] = (name, kind)
        children.setdefault(parent.get("link"), []).append(child_name)
    roots = [link for link in links if link not in parent_joint]
    if len(roots) != 1:
        raise ConfigurationError(f"URDF needs exactly one root link (bolted to the deck), has {roots}")
    chain = [roots[0]]
    while children.get(chain[-1]):
        if len(children[chain[-1]]) > 1:
            raise ConfigurationError(
                f"URDF is not a serial arm: link {chain[-1]!r} has children {children[chain[-1]]}"
            )
        chain.append(children[chain[-1]][0])
    tip = tip_link or chain[-1]
    if tip not in chain:
        raise ConfigurationError(
            f"parameter 'tip_link': {tip!r} is not a link of the arm's chain ({', '.join(chain)})"
        )
    joints = [parent_joint[link][0] for link in chain[1:] if parent_joint[link][1] in MOVABLE_JOINT_TYPES]
    if not joints:
        raise ConfigurationError("URDF has no revolute or prismatic joint: nothing to simulate")
    if PAYLOAD_LINK in links:
        raise ConfigurationError(
            f"URDF already has a link named {PAYLOAD_LINK!r}; the payload is added "
            "by the simulator (parameters payload_mass, payload_inertia)"
        )
    return joints, tip


def _check_limits(joint, name, kind):
    """ConfigurationError unless movable `joint` has <limit> with finite effort, velocity > 0 and lower < upper."""
    limit = joint.find("limit")
    if limit is None:
        raise ConfigurationError(
            f"URDF joint {name!r} ({kind}) has no <limit>; the simulator needs its "
            "effort, velocity, lower and upper limits"
        )
    values = {}
    for attribute, unit in LIMIT_UNITS[kind].items():
        text = limit.get(attribute)
        if text is None:
            raise ConfigurationError(
                f"URDF joint {name!r} ({kind}): <limit> has no {attribute!r}; the simulator "
                "needs its effort, velocity, lower and upper limits"
            )
        value = float(text) if URDF_NUMBER.fullmatch(text) else math.nan
        positive = attribute in ("effort", "velocity")
        if not math.isfinite(value) or (positive and value <= 0):
            raise ConfigurationError(
                f"URDF joint {name!r} ({kind}): <limit {attribute}={text!r}>; allowed: a "
                f"finite number{' > 0' if positive else ''} in {unit}"
            )
        values[attribute] = text, value
    (lower_text, lower), (upper_text, upper) = values["lower"], values["upper"]
    if not lower < upper:
        raise ConfigurationError(
            f"URDF joint {name!r} ({kind}): <limit lower={lower_text!r} upper={upper_text!r}>; "
            "allowed: lower < upper"
        )


def with_payload(urdf_text, tip_link, mass, inertia):
    """`urdf_text` with a fixed payload body of `mass` and principal `inertia` at `tip_link`."""
    ixx, iyy, izz = (repr(float(i)) for i in inertia)
    payload = (
        f"\n  <!-- Payload added by arm_dynamics_pkg: {float(mass)!r} kg at the origin of {tip_link!r}. -->\n"
        f'  <joint name="{PAYLOAD_LINK}_joint" type="fixed">\n'
        f'    <parent link="{tip_link}"/>\n    <child link="{PAYLOAD_LINK}"/>\n'
        f'    <origin xyz="0 0 0" rpy="0 0 0"/>\n  </joint>\n'
        f'  <link name="{PAYLOAD_LINK}">\n    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
        f'      <mass value="{float(mass)!r}"/>\n'
        f'      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>\n'
        f"    </inertial>\n  </link>\n"
    )
    end = urdf_text.rindex("</robot>")
    return urdf_text[:end] + payload + urdf_text[end:]


def arm_urdf(params):
    """(URDF text with payload, movable joint names, tip link) for resolved simulator `params`."""
    if params["model"] == "urdf":
        text = user_urdf(params["urdf_path"])
    else:
        text = packaged_model_urdf(params["model"])
    joints, tip = serial_chain(text, params["tip_link"])
    return with_payload(text, tip, params["payload_mass"], params["payload_inertia"]), joints, tip
