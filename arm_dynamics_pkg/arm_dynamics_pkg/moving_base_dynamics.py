"""Exact dynamics of a serial arm on a prescribed 6-DOF moving deck (paper Eq. 20-21).

More in docs/arm_dynamics.md (arm_dynamics_pkg.moving_base_dynamics).
"""

import numpy as np
import pinocchio
from arm_dynamics_pkg.compiled_rk4 import compiled_rk4
from ship_motion_pkg.deck_messages import FIELDS
from shipsim_common.float_lists import all_finite_floats, floats
from shipsim_common.rotations import quaternion_matrices, rotation_rows, rpy_quaternion


class BaseMotion:
    """Deck state in Pinocchio's free-flyer convention.

    motion: the 19 numbers [configuration (7), twist (6), acceleration (6)], of which
    configuration: [position (world), quaternion x, y, z, w]; twist: [R^T p', R^T omega]
    (body frame); acceleration: its time derivative, [R^T p'' - omega_b x v_b, R^T omega'];
    the three are views of `motion`. rotation: R (deck to world), 3 x 3. Arrays, possibly
    views into a block of samples: not to be modified.
    """

    __slots__ = ("motion", "configuration", "twist", "acceleration", "rotation")

    def __init__(self, motion, rotation):
        self.motion, self.rotation = motion, rotation
        self.configuration, self.twist, self.acceleration = motion[:7], motion[7:13], motion[13:]


def base_motion(deck):
    """The `BaseMotion` of one deck sample (world-frame DeckMotion fields, shape (3,) each)."""
    # Plain floats: numpy's per-call cost dominates 3-vectors (this runs for every deck sample).
    roll, pitch, yaw = floats(deck.orientation_rpy)
    rows = rotation_rows(roll, pitch, yaw)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rows
    x, y, z = floats(deck.linear_velocity)
    vx, vy, vz = r00 * x + r10 * y + r20 * z, r01 * x + r11 * y + r21 * z, r02 * x + r12 * y + r22 * z
    x, y, z = floats(deck.angular_velocity)
    wx, wy, wz = r00 * x + r10 * y + r20 * z, r01 * x + r11 * y + r21 * z, r02 * x + r12 * y + r22 * z
    x, y, z = floats(deck.linear_acceleration)
    ax = r00 * x + r10 * y + r20 * z - (wy * vz - wz * vy)
    ay = r01 * x + r11 * y + r21 * z - (wz * vx - wx * vz)
    az = r02 * x + r12 * y + r22 * z - (wx * vy - wy * vx)
    x, y, z = floats(deck.angular_acceleration)
    motion = np.array(
        (
            *floats(deck.position),
            *rpy_quaternion(roll, pitch, yaw),
            vx,
            vy,
            vz,
            wx,
            wy,
            wz,
            ax,
            ay,
            az,
            r00 * x + r10 * y + r20 * z,
            r01 * x + r11 * y + r21 * z,
            r02 * x + r12 * y + r22 * z,
        )
    )
    return BaseMotion(motion, np.array(rows))


UNIT_TOLERANCE = 1e-6  # on |q|^2 - 1: float32 round trips pass, a scaled quaternion does not


# [m/s, rad/s, m/s², rad/s²] the largest deck twist or acceleration component taken: a
# hundred times what a ship in sea state 9 sees (heave accelerations of a few m/s²), so
# only a broken publisher's motion is refused.
SHIP_MOTION_LIMIT = 1e3


def ship_motion_problem(numbers):
    """Why the 19 numbers of a row `deck_frame_base_motions` takes cannot be used (a phrase), or None."""
    if not all_finite_floats(numbers):
        return "non-finite numbers"
    norm = sum(x * x for x in numbers[3:7])
    if abs(norm - 1.0) > UNIT_TOLERANCE:
        return f"orientation quaternion of squared norm {norm:.9g}, not a unit quaternion"
    largest = max(map(abs, numbers[7:]))
    if largest > SHIP_MOTION_LIMIT:
        return f"a twist or acceleration component of {largest:.3g} (SI), above {SHIP_MOTION_LIMIT:g}"
    return None


def deck_frame_base_motions(rows):
    """The `BaseMotion`s of rows of the 19 numbers an Odometry + AccelStamped pair of the
    contract carries: position (3) and quaternion x, y, z, w (4) of `deck` in `world`,
    then in `deck` axes the twist R^T p', R^T omega (6) and the acceleration R^T p'',
    R^T omega' (6).

    Those are Pinocchio's free-flyer configuration and body twist already, so unlike
    `base_motion` this needs no trigonometry: one cross product turns R^T p'' into the
    body-frame spatial acceleration. `rows`: (n, 19) floats, finite and with unit
    quaternions (`ship_motion_problem` says when not). Converted as one block (a
    sample costs a few numpy calls shared by the block, not a few per sample); each
    row's bits are those it would have alone (elementwise arithmetic only).
    """
    motions = np.array(rows, dtype=float).reshape(-1, FIELDS)  # a copy: the acceleration changes
    motions[:, 13:16] -= np.cross(motions[:, 10:13], motions[:, 7:10])
    return list(map(BaseMotion, motions, quaternion_matrices(motions[:, 3:7])))


def points_in_world(deck_poses, points):
    """(n, 3) world positions of `points` (n, 3) given in `deck`, for the deck poses
    (n, 7: position, quaternion x, y, z, w of `deck` in `world`): p + R x."""
    rotations = quaternion_matrices(deck_poses[:, 3:7])
    return deck_poses[:, :3] + np.einsum("nij,nj->ni", rotations, points)


class MovingBaseDynamics:
    """Eq. (20)-(21) terms of the arm in `urdf_text` bolted (root link) to the moving deck.

    Joint vectors are in the order of Pinocchio's model (the URDF chain, root to tip).
    Not thread-safe: one instance holds its Pinocchio data and scratch arrays.
    """

    def __init__(self, urdf_text, tip_link, gravity):
        self.floating = pinocchio.buildModelFromXML(urdf_text, pinocchio.JointModelFreeFlyer())
        self.floating.gravity = pinocchio.Motion(np.array([0.0, 0.0, -gravity]), np.zeros(3))
        # Fixed-base arm without gravity: its ABA at zero velocity is M_rr^-1 (see module doc).
        self.fixed = pinocchio.buildModelFromXML(urdf_text)
        self.fixed.gravity = pinocchio.Motion.Zero()
        self.floating_data = self.floating.createData()
        self.fixed_data = self.fixed.createData()
        self.tip_frame = self.floating.getFrameId(tip_link)
        self._fixed_tip_frame = self.fixed.getFrameId(tip_link)
        self.joint_names = list(self.fixed.names[1:])
        self.dof = self.fixed.nv
        self._q = np.zeros(self.floating.nq)
        self._v = np.zeros(self.floating.nv)
        self._a = np.zeros(self.floating.nv)
        self._zero = np.zeros(self.dof)
        self._loaded = None  # the BaseMotion in the scratch arrays (RK4 stages share them)
        self._compiled = None

    def compiled_rk4(self):
        """The compiled RK4 step of these models (arm_dynamics_pkg.compiled_rk4), or None where
        it is not built, is switched off or disagrees with this Python path (`compiled_rk4_note`
        says which); made on first use (the controllers never ask)."""
        if self._compiled is None:
            stepper, why = compiled_rk4(self.floating, self.fixed)
            if stepper is not None and not self._agrees_with(stepper):
                stepper, why = (
                    None,
                    "the compiled one disagrees with the Python path (built against another Pinocchio?)",
                )
            self._compiled = (stepper, why)
        return self._compiled[0]

    def compiled_rk4_note(self):
        """Why `compiled_rk4()` is None ('' when it is not)."""
        self.compiled_rk4()
        return self._compiled[1] or ""

    def _agrees_with(self, stepper):
        """One set of accelerations of a moving, turning deck from both paths, to rounding
        (1e-9 relative: a model loaded wrongly is off by far more)."""
        rng = np.random.default_rng(0)
        fields = np.concatenate([[0.1, -0.2, 0.3], [0.1, 0.2, -0.1, 0.0], rng.normal(size=12)])
        fields[3:7] /= np.linalg.norm(fields[3:7])
        (base,) = deck_frame_base_motions([fields])
        q = np.clip(
            rng.uniform(-1.0, 1.0, self.dof), self.fixed.lowerPositionLimit, self.fixed.upperPositionLimit
        )
        v, tau = rng.normal(size=self.dof), rng.normal(size=self.dof) * 100.0
        reference = self.joint_accelerations(q, v, tau, base)
        compiled = stepper.joint_accelerations(q, v, tau, base.motion)
        return bool(np.all(np.abs(compiled - reference) <= 1e-9 * (1.0 + np.abs(reference).max())))

    def _load(self, q, v, base):
        if base is not self._loaded:
            self._q[:7] = base.configuration
            self._v[:6] = base.twist
            self._a[:6] = base.acceleration
            self._loaded = base
        self._q[7:] = q
        self._v[6:] = v

    def _load_configuration(self, q, base):
        if base is not self._loaded:
            self._q[:7] = base.configuration
            self._loaded = None  # twist and acceleration not loaded
        self._q[7:] = q

    def mass_matrix(self, q):
        """M_rr(q), n x n (Eq. 20); independent of the deck pose and motion."""
        mass = pinocchio.crba(self.fixed, self.fixed_data, np.asarray(q, dtype=float)).copy()
        return np.triu(mass) + np.triu(mass, 1).T

    def bias(self, q, v, base):
        """M_rs q''_s + NLT_r (Eq. 20): the joint torques that hold q''_r = 0 on this deck motion."""
        self._load(q, v, base)
        return pinocchio.rnea(self.floating, self.floating_data, self._q, self._v, self._a)[6:]

    def gravity_torque(self, q, base):
        """Joint torques of gravity alone in the deck's attitude (no deck or joint motion)."""
        self._load_configuration(q, base)
        return pinocchio.computeGeneralizedGravity(self.floating, self.floating_data, self._q)[6:].copy()

    def tip_jacobian(self, q, base):
        """6 x n tip Jacobian of the arm joints: [tip point velocity; angular velocity] in world axes."""
        self._load_configuration(q, base)
        jacobian = pinocchio.computeFrameJacobian(
            self.floating,
            self.floating_data,
            self._q,
            self.tip_frame,
            pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED,
        )
        return jacobian[:, 6:].copy()

    def tip_generalized_force(self, q, base, force, moment):
        """J^T [F; M] (Eq. 15): joint torques of a world-frame force and moment at the tip point."""
        return self.tip_jacobian(q, base).T @ np.concatenate([force, moment])

    def solve_mass_matrix(self, q, rhs):
        """M_rr(q)^-1 rhs by the articulated-body algorithm (zero velocity, zero gravity)."""
        return pinocchio.aba(self.fixed, self.fixed_data, q, self._zero, rhs)

    def joint_accelerations(self, q, v, generalized_force, base):
        """q''_r of Eq. (21) for joint-space force Q_r + J^T F_ext = `generalized_force`
        (q, v: arrays or float sequences; an array back)."""
        self._load(q, v, base)
        bias = pinocchio.rnea(self.floating, self.floating_data, self._q, self._v, self._a)
        return pinocchio.aba(
            self.fixed, self.fixed_data, self._q[7:], self._zero, generalized_force - bias[6:]
        )

    def tip_placement(self, q, base):
        """(position, rotation) of the tip frame in world."""
        self._load_configuration(q, base)
        pinocchio.framesForwardKinematics(self.floating, self.floating_data, self._q)
        placement = self.floating_data.oMf[self.tip_frame]
        return placement.translation.copy(), placement.rotation.copy()

    def tip_in_deck(self, q):
        """(position, rotation) of the tip frame in `deck` (the root link): the deck's motion
        does not enter, so the fixed-base arm alone gives it."""
        pinocchio.framesForwardKinematics(self.fixed, self.fixed_data, q)
        placement = self.fixed_data.oMf[self._fixed_tip_frame]
        return placement.translation.copy(), placement.rotation.copy()

    def tip_positions_in_deck(self, positions):
        """(n, 3) tip points in `deck` of the joint positions `positions` (n, dof): the
        point of `tip_in_deck`, for many states."""
        model, data, frame = self.fixed, self.fixed_data, self._fixed_tip_frame
        points = np.empty((len(positions), 3))
        for i, q in enumerate(positions):
            pinocchio.framesForwardKinematics(model, data, q)
            points[i] = data.oMf[frame].translation
        return points

    def link_positions(self, q, base):
        """World positions of every joint origin and of the tip, root to tip (for markers)."""
        self._load_configuration(q, base)
        pinocchio.framesForwardKinematics(self.floating, self.floating_data, self._q)
        joints = [self.floating_data.oMi[i].translation.copy() for i in range(2, self.floating.njoints)]
        return joints + [self.floating_data.oMf[self.tip_frame].translation.copy()]
