"""mmca.robot on numpy arrays: published Puma 560 values (Corke's Robotics Toolbox p560, as
tests/robots uses them), the Jacobian against finite differences of fk, inverse dynamics
against its own linearity in qdd and the published gravity load, IK against fk, batches
against single calls."""
import unittest

import numpy as np

from mmca import robot

QN = robot.configurations["qn"]
QZ = robot.configurations["qz"]


class RobotTest(unittest.TestCase):
    def test_fk_published(self):
        t = robot.fk(QZ)
        self.assertEqual(t.shape, (4, 4))
        np.testing.assert_allclose(t[:3, 3], [0.4521, -0.15005, 0.4318], atol=1e-12)
        np.testing.assert_allclose(t[:3, :3], np.eye(3), atol=1e-12)
        tn = robot.fk(QN)
        np.testing.assert_allclose(tn[:3, 3], [0.5963, -0.15005, -0.01435], atol=5e-5)
        np.testing.assert_allclose(tn[:3, :3], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-12)

    def test_batches_equal_single_calls(self):
        rng = np.random.default_rng(7)
        q = rng.uniform(-2, 2, size=(5, 6))
        batch = robot.fk(q)
        self.assertEqual(batch.shape, (5, 4, 4))
        for i in range(5):
            np.testing.assert_array_equal(batch[i], robot.fk(q[i]))
        self.assertEqual(robot.jacobian(q).shape, (5, 6, 6))
        self.assertEqual(robot.rne(q, q, q).shape, (5, 6))

    def test_jacobian_is_the_derivative_of_fk(self):
        q = np.array([0.3, 0.8, -0.4, 0.5, 0.9, -0.2])
        j = robot.jacobian(q)
        h = 1e-6
        for k in range(6):
            dq = np.zeros(6)
            dq[k] = h
            tp, tm = robot.fk(q + dq), robot.fk(q - dq)
            # translational rows: central difference of the tool position
            np.testing.assert_allclose(j[:3, k], (tp[:3, 3] - tm[:3, 3]) / (2 * h), atol=1e-8)
            # rotational rows: the axis of dR R^T (a skew-symmetric matrix)
            w = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ robot.fk(q)[:3, :3].T
            np.testing.assert_allclose(j[3:, k], [w[2, 1], w[0, 2], w[1, 0]], atol=1e-8)
        with self.assertRaises(ValueError):
            robot.jacobian(q, frame="world")

    def test_dynamics(self):
        np.testing.assert_allclose(robot.gravity(QN), [0, 31.6399, 6.0351, 0, 0.0283, 0], atol=5e-5)
        zero = np.zeros(6)
        np.testing.assert_allclose(robot.rne(QN, zero, zero), robot.gravity(QN), atol=1e-12)
        # tau(q, qd, qdd) = M(q) qdd + tau(q, qd, 0)
        qd = np.array([0.2, -0.5, 0.3, 1.0, -0.7, 0.4])
        qdd = np.array([1.0, 2.0, -1.5, 0.5, 0.3, -2.0])
        np.testing.assert_allclose(robot.rne(QN, qd, qdd),
                                   robot.inertia(QN) @ qdd + robot.rne(QN, qd, zero), atol=1e-9)
        m = robot.inertia(QN)
        np.testing.assert_allclose(m, m.T, atol=1e-12)
        self.assertAlmostEqual(m[0, 0], 3.6594, delta=5e-5)  # Corke 2011, section 9.2.2

    def test_ik_inverts_fk(self):
        target = robot.fk(QN)
        solutions = robot.ik(target)
        self.assertGreaterEqual(len(solutions), 1)
        for s in solutions:
            self.assertTrue(s["within_limits"])
            np.testing.assert_allclose(robot.fk(s["q"]), target, atol=1e-9)
        near = robot.ik(target, near=QN)
        # the nearest of the solutions within the limits, by a second computation
        self.assertAlmostEqual(near["distance"], min(np.linalg.norm(s["q"] - QN) for s in solutions), places=9)
        np.testing.assert_allclose(robot.fk(near["q"]), target, atol=1e-9)
        self.assertGreaterEqual(len(robot.ik(target, all=True)), len(solutions))
        far = np.eye(4)
        far[0, 3] = 5.0
        with self.assertRaises(ValueError):
            robot.ik(far)

    def test_bad_input(self):
        with self.assertRaises(ValueError):
            robot.fk(np.zeros(5))
        with self.assertRaises(ValueError):
            robot.fk(np.full(6, np.nan))
        with self.assertRaises(ValueError):
            robot.rne(np.zeros(6), np.zeros((2, 6)), np.zeros(6))
        with self.assertRaises(ValueError):
            robot.ik(np.eye(3))


if __name__ == "__main__":
    unittest.main()
