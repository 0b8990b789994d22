"""An independent implementation of a bipedlab model in Pinocchio, built inside the tests.

Pinocchio sees an ordinary kinematic tree of revolute-Z joints in the XY plane (gravity -Y);
it knows nothing of bipedlab's absolute angles. Each body's local +Y axis points along its link
from its proximal joint, so its counter-clockwise orientation is
``phi = -sx sy theta + (0 if sy == 1 else pi)`` for the link frame ``(sx, sy)``. Pinocchio's
joint angle is ``phi_k - phi_parent``, a constant linear map ``v = T dtheta``; hence

    D_theta = T^T M_pin T,   (h + G)_theta = T^T nle_pin,   tau_pin = T^-T T_theta.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class PinocchioBiped:
    """Fixed-base (stance foot pinned) and planar floating-base Pinocchio models of a biped."""

    def __init__(self, model, stance=0):
        self.bip = model
        self.links = model.links(stance)
        self.n = len(self.links)
        nseg = len(model.legs[0])
        self.torso = nseg
        frames = np.ones((self.n, 2))
        frames[self.torso + 1 :] = model.swing_frame
        self.frames = frames
        self.slope = -frames[:, 0] * frames[:, 1]
        self.offset = np.where(frames[:, 1] == 1, 0.0, np.pi)
        # Parents: stance chain, torso on the hip, swing chain from the hip.
        parent = []
        for i in range(self.n):
            if i == 0:
                parent.append(-1)
            elif i <= self.torso:
                parent.append(i - 1)
            elif i == self.torso + 1:
                parent.append(self.torso - 1)  # the hip is the top of the last stance segment
            else:
                parent.append(i - 1)
        self.parent = parent
        T = np.zeros((self.n, self.n))
        for i, p in enumerate(parent):
            T[i, i] = self.slope[i]
            if p >= 0:
                T[i, p] -= self.slope[p]
        self.T = T
        self.fixed, self.fixed_foot = self._build(floating=False)
        self.floating, self.floating_foot = self._build(floating=True)
        self.fdata = self.fixed.createData()
        self.ldata = self.floating.createData()

    def _build(self, floating):
        m = pin.Model()
        m.gravity.linear = np.array([0.0, -self.bip.gravity, 0.0])
        root = 0
        if floating:
            jx = m.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "base_x")
            m.appendBodyToJoint(jx, pin.Inertia.Zero(), pin.SE3.Identity())
            jy = m.addJoint(jx, pin.JointModelPY(), pin.SE3.Identity(), "base_y")
            m.appendBodyToJoint(jy, pin.Inertia.Zero(), pin.SE3.Identity())
            root = jy
        ids = []
        for i, seg in enumerate(self.links):
            p = self.parent[i]
            if p < 0:
                parent_id, placement = root, pin.SE3.Identity()
            else:
                parent_id = ids[p]
                placement = pin.SE3(np.eye(3), np.array([0.0, self.links[p].length, 0.0]))
            jid = m.addJoint(parent_id, pin.JointModelRZ(), placement, f"j{i}")
            local_com = seg.com if i <= self.torso else seg.length - seg.com
            I3 = np.diag([seg.inertia, seg.inertia, seg.inertia])
            m.appendBodyToJoint(
                jid, pin.Inertia(seg.mass, np.array([0.0, local_com, 0.0]), I3), pin.SE3.Identity()
            )
            ids.append(jid)
        foot = pin.SE3(np.eye(3), np.array([0.0, self.links[-1].length, 0.0]))
        fid = m.addFrame(pin.Frame("swing_foot", ids[-1], 0, foot, pin.FrameType.OP_FRAME))
        return m, fid

    # -- coordinate maps ---------------------------------------------------------------
    def q(self, theta):
        phi = self.slope * theta + self.offset
        q = np.empty(self.n)
        for i, p in enumerate(self.parent):
            q[i] = phi[i] - (phi[p] if p >= 0 else 0.0)
        return q

    def v(self, dtheta):
        return self.T @ dtheta

    # -- single support ----------------------------------------------------------------
    def mass_matrix(self, theta):
        M = pin.crba(self.fixed, self.fdata, self.q(theta))
        M = np.triu(M) + np.triu(M, 1).T
        return self.T.T @ M @ self.T

    def bias(self, theta, dtheta):
        return self.T.T @ pin.nonLinearEffects(self.fixed, self.fdata, self.q(theta), self.v(dtheta))

    def forward_dynamics(self, theta, dtheta, force):
        """theta_ddot under generalized forces ``force`` (in theta coordinates), by ABA."""
        tau_pin = np.linalg.solve(self.T.T, force)
        a = pin.aba(self.fixed, self.fdata, self.q(theta), self.v(dtheta), tau_pin)
        return np.linalg.solve(self.T, a)

    def swing_foot(self, theta):
        pin.framesForwardKinematics(self.fixed, self.fdata, self.q(theta))
        return self.fdata.oMf[self.fixed_foot].translation[:2].copy()

    # -- flight and impact -------------------------------------------------------------
    def _Ta(self):
        n = self.n
        Ta = np.zeros((n + 2, n + 2))
        Ta[0, n] = Ta[1, n + 1] = 1.0  # pin order: x_b, y_b, joints
        Ta[2:, :n] = self.T
        return Ta

    def flight_mass_matrix(self, theta):
        qf = np.concatenate([[0.0, 0.0], self.q(theta)])
        M = pin.crba(self.floating, self.ldata, qf)
        M = np.triu(M) + np.triu(M, 1).T
        Ta = self._Ta()
        return Ta.T @ M @ Ta

    def impact(self, theta, dtheta):
        """(dtheta_plus, impulse, stance-foot velocity) from pin.impulseDynamics."""
        n = self.n
        qf = np.concatenate([[0.0, 0.0], self.q(theta)])
        Ta = self._Ta()
        vf = Ta @ np.concatenate([dtheta, [0.0, 0.0]])
        pin.computeJointJacobians(self.floating, self.ldata, qf)
        pin.framesForwardKinematics(self.floating, self.ldata, qf)
        J = pin.getFrameJacobian(
            self.floating, self.ldata, self.floating_foot, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )[:2]
        v_after = pin.impulseDynamics(self.floating, self.ldata, qf, vf, J, 0.0, 0.0)
        dq = np.linalg.solve(Ta, v_after)
        return dq[:n], self.ldata.impulse_c.copy(), dq[n:]
