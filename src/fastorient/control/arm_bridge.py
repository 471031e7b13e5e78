"""The arm bridge's core: camera twists and wrist targets become UR joint velocities.

A real UR arm under ur_robot_driver takes joint velocities (``joint_group_vel_controller``), while
the servo and the grasp supervisor speak camera twists (optical frame: x right, y down,
z forward; m/s, rad/s, of the camera origin) and wrist_3 targets. :class:`ArmBridge` sits in
between, without ROS, so every rule below is unit-tested; ``arm_bridge_node`` only converts
messages. The kinematics are its own (:class:`fastorient.control.arm_kinematics.ArmChain`,
from the URDF), not PyBullet's, because PyBullet does not run next to the real arm.

Each :meth:`ArmBridge.update` (at the control rate, with the measured joints):

1. malformed joints (wrong length, non-finite) -> zero, status "invalid joints";
2. a twist older than ``twist_timeout`` (or newer by as much: the clock went back) ->
   everything stops (the wrist target too), status "stale twist" until the next command;
3. a wrist target only: wrist_3 alone, ``wrist_gain * error`` capped at ``wrist_max_speed``
   (the camera sits on wrist_3's axis, so the tip only turns: the box is not consulted);
   cleared once within ``wrist_tolerance`` (status "idle", reason "wrist target reached");
4. a twist (and maybe a wrist target, whose speed then replaces the twist's rotation about the
   last joint's axis, which is the optical axis): the twist is rotated into the base frame by
   the tip's rotation; linear components that would leave the workspace box (the tip is on or
   beyond a face and the velocity points out) are removed; damped least squares
   ``qdot = J^T (J J^T + lambda^2 I)^-1 v`` on the joints not held by a limit: a joint within
   ``joint_margin`` of a limit that would move toward it is held (its column removed, the rest
   solve again), and a tip velocity that still points out of the box is projected away;
   near a singularity (smallest singular value of J below ``2 * singularity_threshold``) a
   motion that lowers it further is slowed linearly, and stopped below the threshold, status
   "singular" (motion away from the singularity is not slowed);
5. finally one uniform scale, so that every ``|qdot_i| <= velocity_scale * max_velocity_i``
   (the URDF limits), keeping the direction of motion.

Statuses: "idle", "twist", "wrist", "twist+wrist", "stale twist", "refused" (the last command
was invalid: ValueError, and everything stopped), "invalid joints", "singular", "workspace",
"joint limit: <joint>" (the first joint held). When several apply: singular, then joint
limit, then workspace; under "joint limit" and "workspace" the rest of the motion goes on, and
slowing near a singularity or to the velocity limits shows in the reason only. The reason says
more (empty when there is nothing to say); it never holds per-tick numbers, so a status line
changes only when the situation does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Optional

import numpy as np

from fastorient.control.arm_kinematics import ArmChain

_AXES = "xyz"
_EYE6 = np.eye(6)


@dataclass(frozen=True)
class BridgeConfig:
    """The bridge's limits and gains (SI units, radians).

    Attributes:
        twist_timeout: [s] no fresh twist for longer than this stops everything (watchdog).
        damping: damped least squares lambda > 0 (m and rad mixed, like J's singular values).
        max_linear: [m/s] twists with a faster linear part are refused (ValueError, stop).
        max_angular: [rad/s] twists with a faster angular part are refused.
        velocity_scale: fraction (0, 1] of the URDF velocity limits the bridge may use.
        joint_margin: [rad] within this of a position limit, no velocity toward that limit.
        singularity_threshold: smallest singular value of the 6xN Jacobian below which a motion
            toward the singularity is stopped; between 1x and 2x it is slowed linearly.
        workspace_min, workspace_max: [m] box (base frame, x y z) for the tip position; the
            default is a generous box around a UR10's reach (1.3 m) with the camera 0.2 m past
            the flange, floor at -0.2 m: not a collision model, set it for the cell.
        wrist_gain: [1/s] proportional gain of the wrist_3 target.
        wrist_max_speed: [rad/s] wrist_3 speed toward a target (<= the URDF limit).
        wrist_tolerance: [rad] a wrist target counts as reached within this.
    """

    twist_timeout: float = 0.1
    damping: float = 0.01
    max_linear: float = 0.25
    max_angular: float = 1.0
    velocity_scale: float = 0.5
    joint_margin: float = 0.1
    singularity_threshold: float = 0.02
    workspace_min: tuple = field(default=(-1.3, -1.3, -0.2))
    workspace_max: tuple = field(default=(1.3, 1.3, 1.4))
    wrist_gain: float = 4.0
    wrist_max_speed: float = 1.0
    wrist_tolerance: float = 0.01

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.startswith("workspace_"):
                continue
            _require(isinstance(value, (int, float)) and not isinstance(value, bool)
                     and math.isfinite(value), f.name, f"must be a finite number, got {value!r}")
            if f.name in ("joint_margin", "singularity_threshold"):
                _require(value >= 0, f.name, f"must be >= 0, got {value!r}")
            elif f.name == "velocity_scale":
                _require(0 < value <= 1, f.name, f"must be in (0, 1], got {value!r}")
            else:
                _require(value > 0, f.name, f"must be > 0, got {value!r}")
        lo, hi = np.asarray(self.workspace_min, float), np.asarray(self.workspace_max, float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(np.isfinite(np.r_[lo, hi])) \
                or not np.all(lo < hi):
            raise ValueError(f"workspace_min {self.workspace_min!r} and workspace_max "
                             f"{self.workspace_max!r} must be 3 finite numbers each, min < max")
        object.__setattr__(self, "workspace_min", tuple(float(v) for v in lo))
        object.__setattr__(self, "workspace_max", tuple(float(v) for v in hi))


def _require(ok, name, text) -> None:
    """ValueError naming the field unless ``ok``."""
    if not ok:
        raise ValueError(f"BridgeConfig.{name} {text}")


@dataclass(frozen=True)
class BridgeOutput:
    """One :meth:`ArmBridge.update`: joint velocities (rad/s, chain order), status, reason."""

    qdot: np.ndarray
    status: str
    reason: str = ""


class ArmBridge:
    """Twist / wrist-target to joint-velocity bridge on one :class:`ArmChain`.

    Raises:
        ValueError: ``wrist_max_speed`` above the last joint's URDF velocity limit.
    """

    def __init__(self, chain: ArmChain, config: BridgeConfig = BridgeConfig()):
        if config.wrist_max_speed > chain.max_velocity[-1]:
            raise ValueError(f"wrist_max_speed {config.wrist_max_speed:g} rad/s exceeds the "
                             f"{chain.joint_names[-1]} limit {chain.max_velocity[-1]:g} rad/s")
        self.chain, self.config = chain, config
        self._vmax = config.velocity_scale * chain.max_velocity
        self._wrist_axis = chain.last_axis_in_tip()
        self._box = (np.array(config.workspace_min), np.array(config.workspace_max))
        self._twist: Optional[np.ndarray] = None
        self._t_twist = 0.0
        self._wrist: Optional[float] = None
        self._latched = ("idle", "")

    # ------------------------------------------------------------ commands
    def command_twist(self, twist6, t: float) -> None:
        """Follow a camera-frame twist (vx, vy, vz, wx, wy, wz) received at time ``t`` (s).

        Raises:
            ValueError: not 6 finite values, or over ``max_linear`` / ``max_angular``; the
                bridge has stopped (no earlier twist lingers).
        """
        self._check_time(t)
        try:
            twist = np.asarray(twist6, dtype=float)
        except (TypeError, ValueError):
            twist = None
        if twist is None or twist.shape != (6,) or not np.all(np.isfinite(twist)):
            self.refuse(f"twist must be 6 finite numbers, got {twist6!r}")
        v, w = float(np.linalg.norm(twist[:3])), float(np.linalg.norm(twist[3:]))
        if v > self.config.max_linear:
            self.refuse(f"twist linear speed {v:.3f} m/s exceeds the cap "
                        f"{self.config.max_linear:g} m/s")
        if w > self.config.max_angular:
            self.refuse(f"twist angular speed {w:.3f} rad/s exceeds the cap "
                        f"{self.config.max_angular:g} rad/s")
        self._twist, self._t_twist = twist, float(t)
        self._latched = ("idle", "")

    def command_wrist(self, angle: float, t: float) -> None:
        """Turn wrist_3 to ``angle`` (rad) until reached or replaced; NaN cancels the target.

        The target must lie within the last joint's limits shrunk by ``joint_margin`` (the
        margin holds the joint before it would get there).

        Raises:
            ValueError: infinite or out of range; the bridge has stopped.
        """
        self._check_time(t)
        try:
            angle = float(angle)
        except (TypeError, ValueError):
            self.refuse(f"wrist target must be a number, got {angle!r}")
        if math.isnan(angle):
            self._wrist = None
            return
        lo = self.chain.lower[-1] + self.config.joint_margin
        hi = self.chain.upper[-1] - self.config.joint_margin
        if not lo <= angle <= hi:
            self.refuse(f"wrist target {angle:.4f} rad outside {self.chain.joint_names[-1]}'s "
                        f"range {lo:.4f}..{hi:.4f} rad (limits less joint_margin)")
        self._wrist = angle
        self._latched = ("idle", "")

    def stop(self, reason: str = "stopped") -> None:
        """Drop the twist and the wrist target: zero from the next update (status "idle")."""
        self._twist, self._wrist = None, None
        self._latched = ("idle", reason)

    def refuse(self, reason: str) -> None:
        """Stop, report status "refused" with ``reason`` until the next command, and raise.

        Raises:
            ValueError: always, with ``reason`` (for the caller to log).
        """
        self._twist, self._wrist = None, None
        self._latched = ("refused", reason)
        raise ValueError(reason)

    @property
    def wrist_target(self) -> Optional[float]:
        """The active wrist_3 target (rad), or None."""
        return self._wrist

    # -------------------------------------------------------------- update
    def update(self, q, t: float) -> BridgeOutput:
        """Joint velocities for the measured joints ``q`` (chain order) at time ``t`` (s)."""
        n = self.chain.n_joints
        zero = np.zeros(n)
        try:
            q = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            q = np.full(n, np.nan)
        if q.shape != (n,) or not np.all(np.isfinite(q)):
            return BridgeOutput(zero, "invalid joints", f"expected {n} finite joint positions")
        self._check_time(t)
        if self._twist is not None:
            age = t - self._t_twist
            if abs(age) > self.config.twist_timeout:  # too old, or the clock went back
                self._twist, self._wrist = None, None
                self._latched = ("stale twist", f"no twist for {self.config.twist_timeout:g} s: "
                                                "stopped")
        wrist_speed = None
        if self._wrist is not None:
            error = self._wrist - q[-1]
            if abs(error) <= self.config.wrist_tolerance:
                self._wrist = None
                if self._twist is None:
                    self._latched = ("idle", "wrist target reached")
            else:
                cap = self.config.wrist_max_speed
                wrist_speed = float(np.clip(self.config.wrist_gain * error, -cap, cap))
        if self._twist is None and wrist_speed is None:
            return BridgeOutput(zero, *self._latched)
        if self._twist is None:
            qdot = zero.copy()
            qdot[-1] = wrist_speed
            notes = []
            held = self._toward_limit(q, qdot)
            qdot[held] = 0.0
            if held.any():
                notes.append(self._limit_note(held))
            return self._finish(qdot, "wrist", notes)
        return self._twist_update(q, wrist_speed)

    def _twist_update(self, q, wrist_speed) -> BridgeOutput:
        chain = self.chain
        twist = self._twist.copy()
        mode = "twist"
        if wrist_speed is not None:
            a = self._wrist_axis
            twist[3:] += (wrist_speed - twist[3:] @ a) * a
            mode = "twist+wrist"
        pos, rot, jac = chain.fk_and_jacobian(q)
        v = np.concatenate([rot @ twist[:3], rot @ twist[3:]])
        notes = []
        lo, hi = self._box
        at_max, at_min = pos >= hi, pos <= lo
        out = (at_max & (v[:3] > 0)) | (at_min & (v[:3] < 0))
        if out.any():
            v[:3][out] = 0.0
        rows = np.zeros(3, bool)                     # box faces whose motion is projected away
        held = np.zeros(chain.n_joints, bool)
        qdot = np.zeros(chain.n_joints)
        for _ in range(chain.n_joints + 4):
            qdot = self._dls(jac, v, ~held, rows)
            lin = jac[:3] @ qdot
            new_rows = ((at_max & (lin > 1e-12)) | (at_min & (lin < -1e-12))) & ~rows
            if new_rows.any():
                rows |= new_rows
                continue
            toward = self._toward_limit(q, qdot) & ~held
            if not toward.any():
                break
            held |= toward
        else:
            status = self._limit_note(held)[0] if held.any() else "workspace"
            return BridgeOutput(np.zeros(chain.n_joints), status,
                                "no motion found that keeps the joint limits and the box")
        if held.any():
            notes.append(self._limit_note(held))
        if out.any() or rows.any():
            faces = [("+" if at_max[i] else "-") + _AXES[i] for i in range(3) if out[i] or rows[i]]
            notes.append(("workspace", "tip on the workspace box's " + " ".join(faces)
                          + " face: motion beyond it removed"))
        scale, note = self._singularity_scale(q, jac, qdot)
        if note:
            notes.append(("singular" if scale == 0.0 else None, note))
        return self._finish(qdot * scale, mode, notes)

    # ------------------------------------------------------------- helpers
    def _dls(self, jac, v, free, rows) -> np.ndarray:
        """Damped least squares on the free joints, then zero tip velocity along ``rows``."""
        qdot = np.zeros(jac.shape[1])
        jf = jac[:, free]
        if jf.shape[1] == 0:
            return qdot
        lam2 = self.config.damping ** 2
        qf = jf.T @ np.linalg.solve(jf @ jf.T + lam2 * _EYE6, v)
        if rows.any():
            a = jf[:3][rows]
            qf = qf - np.linalg.pinv(a, rcond=1e-9) @ (a @ qf)
        qdot[free] = qf
        return qdot

    def _toward_limit(self, q, qdot) -> np.ndarray:
        m = self.config.joint_margin
        return (((q <= self.chain.lower + m) & (qdot < 0))
                | ((q >= self.chain.upper - m) & (qdot > 0)))

    def _limit_note(self, held) -> tuple[str, str]:
        names = [self.chain.joint_names[i] for i in np.flatnonzero(held)]
        return ("joint limit: " + names[0], f"{', '.join(names)} within "
                f"{self.config.joint_margin:g} rad of a limit: not moved toward it")

    def _singularity_scale(self, q, jac, qdot) -> tuple[float, str]:
        """(factor in [0, 1], note) from the smallest singular value and where qdot leads."""
        thr = self.config.singularity_threshold
        peak = float(np.max(np.abs(qdot)))
        if thr <= 0 or peak < 1e-12:  # no guard, or no motion to speak of
            return 1.0, ""
        sigma = float(np.linalg.svd(jac, compute_uv=False)[-1])
        if sigma >= 2 * thr:
            return 1.0, ""
        probe = q + (qdot / peak) * 1e-4     # 1e-4 rad along the motion
        ahead = float(np.linalg.svd(self.chain.jacobian(probe), compute_uv=False)[-1])
        if ahead > sigma:
            return 1.0, ""
        factor = min(1.0, max(0.0, (sigma - thr) / thr))
        if factor == 0.0:
            return 0.0, (f"smallest singular value below {thr:g}: stopped "
                         "(only motion away from the singularity is allowed)")
        return factor, "slowed near a singularity"

    def _finish(self, qdot, mode, notes) -> BridgeOutput:
        """Uniform scale to the velocity limits; status = the first of singular, joint limit,
        workspace that applies, else ``mode``; reason = the notes joined."""
        ratio = float(np.max(np.abs(qdot) / self._vmax))
        if ratio > 1.0:
            qdot = qdot / ratio
            notes = notes + [(None, "scaled down to the joint velocity limits")]
        status = mode
        for prefix in ("singular", "joint limit", "workspace"):
            hit = [st for st, _ in notes if st and st.startswith(prefix)]
            if hit:
                status = hit[0]
                break
        return BridgeOutput(qdot, status, "; ".join(text for _, text in notes))

    @staticmethod
    def _check_time(t) -> None:
        if not (isinstance(t, (int, float, np.floating, np.integer)) and math.isfinite(t)):
            raise ValueError(f"time must be a finite number of seconds, got {t!r}")


__all__ = ["ArmBridge", "BridgeConfig", "BridgeOutput"]
