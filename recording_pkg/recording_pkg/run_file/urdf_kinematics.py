"""Parent-to-child transforms of every URDF joint, and the origins of its links, for given
joint positions (Pinocchio).

The transforms are what /tf carries for a robot: one per URDF joint, from its parent
link's frame to its child link's frame, computed from Pinocchio's forward kinematics
of the links (placement of parent)^-1 * (placement of child).
"""

import xml.etree.ElementTree as ElementTree

import numpy as np


class UrdfError(ValueError):
    """A URDF that cannot be parsed or built into a model."""


class UrdfKinematics:
    """Forward kinematics of the links of one URDF."""

    def __init__(self, urdf_text):
        import pinocchio

        self._pin = pinocchio
        try:
            root = ElementTree.fromstring(urdf_text)
            self.model = pinocchio.buildModelFromXML(urdf_text)
        except (ElementTree.ParseError, ValueError, RuntimeError) as error:
            raise UrdfError(f"robot description is not a usable URDF: {error}") from None
        self.data = self.model.createData()
        self.joints = [
            (j.get("name"), j.find("parent").get("link"), j.find("child").get("link"))
            for j in root.findall("joint")
        ]
        children = {child for _, _, child in self.joints}
        links = [link.get("name") for link in root.findall("link")]
        roots = [name for name in links if name not in children]
        self.root_link = roots[0] if roots else links[0]
        self._frame = {name: self.model.getFrameId(name, pinocchio.BODY) for name in links}
        # Where each named joint's coordinates sit in q; continuous joints keep (cos, sin).
        self._slots = {self.model.names[i]: (j.idx_q, j.nq) for i, j in enumerate(self.model.joints) if i > 0}

    def configuration(self, names, positions):
        """Pinocchio q from joint names and positions (joints not named stay at neutral)."""
        q = self._pin.neutral(self.model)
        for name, value in zip(names, positions):
            slot = self._slots.get(name)
            if slot is None:
                continue
            index, size = slot
            if size == 1:
                q[index] = value
            elif size == 2:
                q[index], q[index + 1] = np.cos(value), np.sin(value)
        return q

    def link_origins(self, names, positions):
        """{link: origin (3,) in the root link's frame} for the joint positions given."""
        self._pin.framesForwardKinematics(self.model, self.data, self.configuration(names, positions))
        root = self.data.oMf[self._frame[self.root_link]]
        return {
            link: np.array(root.actInv(self.data.oMf[frame]).translation)
            for link, frame in self._frame.items()
        }

    def joint_transforms(self, names, positions):
        """[(parent link, child link, translation (3,), quaternion xyzw (4,))] per URDF joint."""
        self._pin.framesForwardKinematics(self.model, self.data, self.configuration(names, positions))
        placements = self.data.oMf
        transforms = []
        for _, parent, child in self.joints:
            relative = placements[self._frame[parent]].actInv(placements[self._frame[child]])
            rotation = self._pin.Quaternion(relative.rotation)
            transforms.append(
                (
                    parent,
                    child,
                    np.array(relative.translation),
                    np.array([rotation.x, rotation.y, rotation.z, rotation.w]),
                )
            )
        return transforms
