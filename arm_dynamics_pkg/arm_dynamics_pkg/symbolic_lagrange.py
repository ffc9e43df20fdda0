"""The paper's own method: a symbolically derived Lagrange model evaluated numerically.

More in docs/arm_dynamics.md (arm_dynamics_pkg.symbolic_lagrange).
"""

import math
from dataclasses import dataclass

import numpy as np
import sympy

from shipsim_common.rotations import rpy_rates


@dataclass(frozen=True)
class Body:
    """A rigid body fixed in DH frame `frame` (0 = deck): mass, centre of mass and
    inertia about it (3x3), both in that frame's axes."""

    frame: int
    mass: float
    centre: tuple
    inertia: tuple


@dataclass(frozen=True)
class DHArm:
    """A serial arm of revolute joints by Eq. (6): link i has theta = q_i + offset, d, a, alpha."""

    offsets: tuple
    d: tuple
    a: tuple
    alpha: tuple
    bodies: tuple
    tip: tuple  # tip point in the last DH frame

    @property
    def dof(self):
        return len(self.offsets)


def _diagonal(x, y, z):
    return ((x, 0.0, 0.0), (0.0, y, 0.0), (0.0, 0.0, z))


STRENGTH_AMPLIFIER = DHArm(
    offsets=(0.0, math.pi / 2, -math.pi / 2),
    d=(0.9, 0.0, 0.0),
    a=(-0.25, 1.5, 1.5),
    alpha=(math.pi / 2, 0.0, 0.0),
    bodies=(
        Body(1, 350.0, (0.25, -0.45, 0.0), _diagonal(37.6, 28.0, 37.6)),  # turret, vertical = y1
        Body(2, 150.0, (-0.8, 0.0, 0.0), _diagonal(1.0, 28.6, 28.6)),  # boom
        Body(3, 100.0, (-0.9, 0.0, 0.0), _diagonal(0.375, 18.9375, 18.9375)),
    ),  # forearm
    tip=(0.0, -0.35, 0.0),
)


def _rotation(axis, angle):
    c, s = sympy.cos(angle), sympy.sin(angle)
    if axis == "x":
        return sympy.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return sympy.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return sympy.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _dh(theta, d, a, alpha):
    """Eq. (6)."""
    ct, st, ca, sa = sympy.cos(theta), sympy.sin(theta), sympy.cos(alpha), sympy.sin(alpha)
    return sympy.Matrix(
        [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
    )


def _vee(skew):
    return sympy.Matrix([skew[2, 1], skew[0, 2], skew[1, 0]])


def _constant(value):
    """Exact sympy numbers for the multiples of pi/2 in a DH table (clean trigonometry)."""
    for k in range(-4, 5):
        if abs(value - k * math.pi / 2) < 1e-15:
            return k * sympy.pi / 2
    return sympy.Float(value)


def derive(arm, payload_mass, payload_inertia, gravity):
    """Symbolic Eq. (20) arm rows: (symbols, M_rr, M_rs q''_s + NLT_r - J^T F_ext).

    symbols: dict of q, qd (joint), s, sd, sdd (sea state [roll, pitch, yaw, surge, sway,
    heave] and its rates), force, moment (tip wrench in world axes at the tip point).
    """
    n = arm.dof
    q = sympy.Matrix(sympy.symbols(f"q1:{n + 1}"))
    qd = sympy.Matrix(sympy.symbols(f"qd1:{n + 1}"))
    s = sympy.Matrix(sympy.symbols("roll pitch yaw surge sway heave"))
    sd = sympy.Matrix(sympy.symbols("roll_d pitch_d yaw_d surge_d sway_d heave_d"))
    sdd = sympy.Matrix(sympy.symbols("roll_dd pitch_dd yaw_dd surge_dd sway_dd heave_dd"))
    force = sympy.Matrix(sympy.symbols("fx fy fz"))
    moment = sympy.Matrix(sympy.symbols("mx my mz"))
    coordinates, rates = q.col_join(s), qd.col_join(sd)

    sea_rotation = _rotation("z", s[2]) * _rotation("y", s[1]) * _rotation("x", s[0])  # Eq. (7)
    sea_rotation_rate = sum((sea_rotation.diff(s[k]) * sd[k] for k in range(3)), sympy.zeros(3, 3))
    frames = [
        sympy.Matrix(sympy.BlockMatrix([[sea_rotation, s[3:, 0]], [sympy.zeros(1, 3), sympy.ones(1, 1)]]))
    ]
    omegas = [_vee(sea_rotation.T * sea_rotation_rate)]  # deck angular velocity in deck axes
    for i in range(n):
        link = _dh(q[i] + _constant(arm.offsets[i]), arm.d[i], arm.a[i], _constant(arm.alpha[i]))
        frames.append(frames[-1] * link)  # Eq. (8)
        omegas.append(link[:3, :3].T * (omegas[-1] + sympy.Matrix([0, 0, qd[i]])))  # Eq. (12)-(13)

    payload = Body(n, payload_mass, arm.tip, _diagonal(*payload_inertia))
    kinetic, potential = sympy.Integer(0), sympy.Integer(0)
    for body in arm.bodies + (payload,):
        frame = frames[body.frame]
        centre = frame[:3, :3] * sympy.Matrix(body.centre) + frame[:3, 3]
        velocity = centre.jacobian(coordinates) * rates  # Eq. (10)
        omega = omegas[body.frame]
        kinetic += (
            body.mass * velocity.dot(velocity) + (omega.T * sympy.Matrix(body.inertia) * omega)[0]
        ) / 2  # Eq. (14)
        potential += body.mass * gravity * centre[2]  # Eq. (9)

    tip = frames[n][:3, :3] * sympy.Matrix(arm.tip) + frames[n][:3, 3]
    tip_omega = frames[n][:3, :3] * omegas[n]
    generalized_tip = tip.jacobian(q).T * force + tip_omega.jacobian(qd).T * moment  # Eq. (15)

    momentum = sympy.Matrix([kinetic.diff(v) for v in qd])  # dT/dq' (the listing's Lv)
    mass_matrix = momentum.jacobian(qd)
    bias = (
        momentum.jacobian(coordinates) * rates
        + momentum.jacobian(sd) * sdd  # Eq. (18)
        - sympy.Matrix([kinetic.diff(c) for c in q])
        + sympy.Matrix([potential.diff(c) for c in q])
        - generalized_tip
    )
    symbols = dict(q=q, qd=qd, s=s, sd=sd, sdd=sdd, force=force, moment=moment)
    return symbols, mass_matrix, bias


class SymbolicLagrangeArm:
    """Numeric evaluation of `derive(...)`: joint accelerations by Eq. (21).

    Joint order: the DH chain, root to tip (slew, shoulder, elbow for STRENGTH_AMPLIFIER).
    """

    def __init__(
        self, arm=STRENGTH_AMPLIFIER, payload_mass=226.8, payload_inertia=(0.0, 0.0, 0.0), gravity=9.80665
    ):
        symbols, mass_matrix, bias = derive(arm, payload_mass, payload_inertia, gravity)
        arguments = [symbols[k] for k in ("q", "qd", "s", "sd", "sdd", "force", "moment")]
        self._evaluate = sympy.lambdify(arguments, [mass_matrix, bias], modules="numpy", cse=True)
        self.dof = arm.dof

    def terms(self, q, v, deck, tip_wrench=None):
        """(M_rr, M_rs q''_s + NLT_r - J^T F_ext) at joint state (q, v) on a deck sample."""
        rpy = [float(a) for a in deck.orientation_rpy]
        rates, accelerations = rpy_rates(rpy, deck.angular_velocity, deck.angular_acceleration)
        s = rpy + [float(x) for x in deck.position]
        sd = list(rates) + [float(x) for x in deck.linear_velocity]
        sdd = list(accelerations) + [float(x) for x in deck.linear_acceleration]
        force, moment = tip_wrench if tip_wrench is not None else ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        mass, bias = self._evaluate(list(q), list(v), s, sd, sdd, list(force), list(moment))
        return np.array(mass, dtype=float), np.array(bias, dtype=float).reshape(self.dof)

    def forward_dynamics(self, q, v, tau, deck, tip_wrench=None):
        """q'' = M_rr^-1 [Q_r + J^T F_ext - NLT_r - M_rs q''_s] (Eq. 21)."""
        mass, bias = self.terms(q, v, deck, tip_wrench)
        return np.linalg.solve(mass, np.asarray(tau, dtype=float) - bias)
