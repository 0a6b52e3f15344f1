"""The adaptive TS-fuzzy MRAC of src/control/ written again in Python/numpy, as a pythonfmu 0.7.0
Fmi2Slave with the interface names of the TsFuzzyMrac FMU (a subset of its outputs).

Build:   .venv/bin/pythonfmu build -f benches/controller_numpy.py -d <dir>
Used by: benches/compare_pythonfmu.py (performance comparison against the Rust FMU).

The formulation is exactly the one of src/control/ (docs/formulation.md):
- link-side coordinates z = [x1, x2, z3, z4] with z3, z4 backward differences of the sampled
  link velocity x2 (differentiator primed with x2_prev = x2(0), z3_prev = 0 at initialization);
- reference model x_m' = A_m x_m + B_m r in companion form, c = [4w^4, 10w^3, 10w^2, 5w],
  driven by r = qd'''' + c . [qd, qd', qd'', qd'''] held over the step, one classical RK4 step;
- rule weights m_j = mu_j / sum(mu): EFM mu1 = (sinc x1 - alpha)/(1 - alpha) with alpha =
  sin(Omega)/Omega, sinc saturated at alpha for |x1| >= Omega, sinc(0) = 1; LFM triangles at
  -pi, 0, pi, saturated outside;
- PDC torque u = sum_j m_j (L_j r - K_j . z), clamped to [-uMax, uMax];
- adaptive law (forward Euler): s = p . e with p = P1[3,:] * [1, w^-1, w^-2, w^-3],
  Kdot_j = gamma m_j s Gphi z / n - sigma (K_j - K_j(0)), Ldot_j = -gamma gr m_j s r / n -
  sigma (L_j - L_j(0)), gamma = gammaBar w^5 / bhat, Gphi = diag(1, w^-2, w^-4, w^-6),
  gr = w^-8, n = 1 + z'Gphi z + gr r^2 if normalized else 1;
- P1 from A1'P1 + P1 A1 = -Q1 for the w = 1 model (scipy.linalg.solve_continuous_lyapunov),
  P = w^3 D P1 D for the output V = e'Pe;
- initial gains K_j(0) = (a_j + c)/bhat, L_j(0) = 1/bhat with a_j = [-g_j R kJ, 0,
  -(g_j R + kI + kJ), 0], R = Mhat ghat Lhat / Ihat, kI = khat/Ihat, kJ = khat/Jhat,
  bhat = khat/(Ihat Jhat); slopes g = [1, alpha] (EFM) or [-1, 1, -1] (LFM).
"""

import math

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

MAX_RULES = 3


def companion_coefficients(w):
    w2 = w * w
    return np.array([4.0 * w2 * w2, 10.0 * w2 * w, 10.0 * w2, 5.0 * w])


def companion_matrix(c):
    a = np.zeros((4, 4))
    a[0, 1] = a[1, 2] = a[2, 3] = 1.0
    a[3, :] = -c
    return a


class TsFuzzyMracNumpy(Fmi2Slave):
    author = "tsfuzzy_fmu benches"
    description = "Python/numpy re-implementation of the TsFuzzyMrac controller (benchmark reference)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # Inputs
        self.x = np.zeros(4)
        self.qd = np.zeros(5)
        # Parameters (defaults of TsFuzzyMrac)
        self.fuzzyModel = 1
        self.adaptive = True
        self.omega0 = 20.0
        self.gammaBar = 100.0
        self.sigma = 0.1
        self.normalized = False
        self.Q1 = np.ones(4)
        self.Ihat = 0.03
        self.Jhat = 0.004
        self.Lhat = 1.0
        self.ghat = 9.8
        self.Mhat = 0.2687
        self.khat = 28.0
        self.Omega = 2.85
        self.uMax = 10.0
        # Outputs
        self.u = 0.0
        self.e1 = 0.0
        self.V = 0.0
        self.xm = np.zeros(4)
        self.K = np.zeros((MAX_RULES, 4))
        self.L = np.zeros(MAX_RULES)

        def vec(arr, i):
            def get():
                return float(arr[i])

            def set_(v):
                arr[i] = v

            return get, set_

        for i in range(4):
            g, s = vec(self.x, i)
            self.register_variable(Real(f"x[{i + 1}]", causality=Fmi2Causality.input, getter=g, setter=s))
        for i, name in enumerate(["qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4"]):
            g, s = vec(self.qd, i)
            self.register_variable(Real(name, causality=Fmi2Causality.input, getter=g, setter=s))
        self.register_variable(Real("u", causality=Fmi2Causality.output))
        for i in range(4):
            g, _ = vec(self.xm, i)
            self.register_variable(Real(f"xm[{i + 1}]", causality=Fmi2Causality.output, getter=g))
        self.register_variable(Real("e1", causality=Fmi2Causality.output))
        self.register_variable(Real("V", causality=Fmi2Causality.output))
        par = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        self.register_variable(Integer("fuzzyModel", **par))
        self.register_variable(Boolean("adaptive", **par))
        for name in ["omega0", "gammaBar", "sigma"]:
            self.register_variable(Real(name, **par))
        self.register_variable(Boolean("normalized", **par))
        for i in range(4):
            g, s = vec(self.Q1, i)
            self.register_variable(Real(f"Q1[{i + 1}]", getter=g, setter=s, **par))
        for name in ["Ihat", "Jhat", "Lhat", "ghat", "Mhat", "khat", "Omega", "uMax"]:
            self.register_variable(Real(name, **par))

    # ------------------------------------------------------------------ construction

    def _build(self):
        if self.fuzzyModel not in (1, 2):
            raise ValueError(f"fuzzyModel = {self.fuzzyModel} must be 1 (EFM) or 2 (LFM)")
        w = float(self.omega0)
        self.efm = self.fuzzyModel == 1
        self.alpha = math.sin(self.Omega) / self.Omega
        slopes = [1.0, self.alpha, 0.0] if self.efm else [-1.0, 1.0, -1.0]
        self.n_rules = 2 if self.efm else 3
        self.c = companion_coefficients(w)
        # Lyapunov equation for the w = 1 model: A1' P1 + P1 A1 = -Q1.
        a1 = companion_matrix(companion_coefficients(1.0))
        q1 = np.diag(self.Q1)
        p1 = solve_continuous_lyapunov(a1.T, -q1)
        p1 = 0.5 * (p1 + p1.T)
        d = np.diag([1.0, 1.0 / w, 1.0 / w**2, 1.0 / w**3])
        self.P = w**3 * d @ p1 @ d
        self.pb = p1[3, :] * np.array([1.0, 1.0 / w, 1.0 / w**2, 1.0 / w**3])
        # Initial (matching) gains of the nominal rules.
        b_hat = self.khat / (self.Ihat * self.Jhat)
        k_i = self.khat / self.Ihat
        k_j = self.khat / self.Jhat
        rate = self.Mhat * self.ghat * self.Lhat / self.Ihat
        self.K0 = np.zeros((MAX_RULES, 4))
        self.L0 = np.zeros(MAX_RULES)
        for j in range(self.n_rules):
            gam = slopes[j] * rate
            a = np.array([-gam * k_j, 0.0, -(gam + k_i + k_j), 0.0])
            self.K0[j] = (a + self.c) / b_hat
            self.L0[j] = 1.0 / b_hat
        # Adaptive law.
        w2 = w**-2
        self.gamma = self.gammaBar * w**5 / b_hat
        self.gphi = np.array([1.0, w2, w2 * w2, w2 * w2 * w2])
        self.gr = w2 * w2 * w2 * w2
        # Reference model.
        self.Am = companion_matrix(self.c)
        self.Bm = np.array([0.0, 0.0, 0.0, 1.0])

    def exit_initialization_mode(self):
        self._build()
        # Reset: gains at their initial values, x_m on the trajectory, differentiator primed.
        self.K = self.K0.copy()
        self.L = self.L0.copy()
        self.xm[:] = self.qd[:4]
        self.x2_prev = float(self.x[1])
        self.z3_prev = 0.0
        e = np.array([self.x[0], self.x[1], 0.0, 0.0]) - self.xm
        self.u = 0.0
        self.e1 = float(e[0])
        self.V = float(e @ self.P @ e)

    # ------------------------------------------------------------------ the sampled law

    def _weights(self, x1):
        if self.efm:
            a = self.alpha
            if abs(x1) >= self.Omega:
                s = a
            elif x1 == 0.0:
                s = 1.0
            else:
                s = min(max(math.sin(x1) / x1, a), 1.0)
            mu1 = min(max((s - a) / (1.0 - a), 0.0), 1.0)
            mu = np.array([mu1, 1.0 - mu1, 0.0])
        else:
            x = min(max(x1, -math.pi), math.pi)
            if x <= 0.0:
                w = -x / math.pi
                mu = np.array([w, 1.0 - w, 0.0])
            else:
                w = x / math.pi
                mu = np.array([0.0, 1.0 - w, w])
        total = mu.sum()
        return mu / total if total > 0.0 else np.full(MAX_RULES, np.nan)

    def _reference_rk4(self, xm, r, h):
        f = lambda x: self.Am @ x + self.Bm * r  # noqa: E731
        k1 = f(xm)
        k2 = f(xm + 0.5 * h * k1)
        k3 = f(xm + 0.5 * h * k2)
        k4 = f(xm + h * k3)
        return xm + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def do_step(self, current_time, step_size):
        h = step_size
        x, qd = self.x, self.qd
        z3 = (x[1] - self.x2_prev) / h
        z4 = (z3 - self.z3_prev) / h
        z = np.array([x[0], x[1], z3, z4])
        r = qd[4] + self.c @ qd[:4]
        e = z - self.xm
        m = self._weights(float(z[0]))
        u = float(m @ (self.L * r - self.K @ z))
        u = min(max(u, -self.uMax), self.uMax)
        K, L = self.K, self.L
        if self.adaptive:
            s = float(self.pb @ e)
            n = 1.0 + float(self.gphi @ (z * z)) + self.gr * r * r if self.normalized else 1.0
            g = self.gamma * m * s / n
            K = K + h * (np.outer(g, self.gphi * z) - self.sigma * (K - self.K0))
            L = L + h * (-g * self.gr * r - self.sigma * (L - self.L0))
        xm = self._reference_rk4(self.xm, r, h)
        v = float(e @ self.P @ e)
        if not (math.isfinite(u) and math.isfinite(v) and np.isfinite(K).all()
                and np.isfinite(L).all() and np.isfinite(xm).all()):
            return False  # discard: outputs keep their last finite values
        self.K, self.L = K, L
        self.xm[:] = xm
        self.x2_prev = float(z[1])
        self.z3_prev = float(z[2])
        self.u, self.e1, self.V = u, float(e[0]), v
        return True
