"""An independent reference for the engine: DESIGN §2 written with dense matrices.

Nothing here comes from the C++ code. Expressions go through sympy (exact symbolic
derivatives instead of jets), every constraint level is a numpy pseudo-inverse of the full
matrices (A = L̄⊗I₃, N₁ = I − A⁺A, p₂ = J N₁, N₁₂, …) instead of the closed forms, and the
integration is scipy's DOP853 at tight tolerances restarted at every control instant.

samples(scenario) returns the rows of `guk run`'s samples.csv as floats, in the same order.
Only the scenario features the reference cases use are read: explicit robots, edges, leader
links and h, formation params and lets (a ternary whose condition is one comparison becomes
a sympy Piecewise), both leader modes, both actuations,
the region on or off, and robots that differ from the model: `plant` (the robots move by
their own M and F of eq. (1)), `disturbance.force` (a force in the rows of eq. (1), with i the
node index) and `actuation.torque_limit` (each wheel's torque of U = P⁺Fᶜ clipped).
"""

import math

import numpy as np
import sympy
from scipy.integrate import solve_ivp

T = sympy.Symbol("t")
FUNCTIONS = {
    "sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan, "asin": sympy.asin,
    "acos": sympy.acos, "atan": sympy.atan, "atan2": sympy.atan2, "sinh": sympy.sinh,
    "cosh": sympy.cosh, "tanh": sympy.tanh, "exp": sympy.exp, "log": sympy.log,
    "sqrt": sympy.sqrt, "abs": sympy.Abs, "min": sympy.Min, "max": sympy.Max,
    "pow": sympy.Pow, "pi": sympy.pi, "e": sympy.E, "t": T,
}


def split_ternary(text):
    """'c ? a : b' at the top level (a may hold ternaries of its own) -> (c, a, b), else None."""
    depth, question, inner = 0, None, 0
    for i, ch in enumerate(text):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif depth == 0 and ch == "?":
            if question is None:
                question = i
            else:
                inner += 1
        elif depth == 0 and ch == ":" and question is not None:
            if inner == 0:
                return text[:question], text[question + 1:i], text[i + 1:]
            inner -= 1
    return None


def parse(source, names):
    """The expression language in sympy: a ternary is a Piecewise (its condition one comparison)."""
    text = str(source).replace("^", "**")
    parts = split_ternary(text)
    if parts is None:
        return sympy.sympify(text, locals=names)
    condition, then, otherwise = (parse(part, names) for part in parts)
    return sympy.Piecewise((then, condition), (otherwise, True))


def compile_expressions(sources, params, lets):
    """Each source → a function t ↦ (value, d/dt, d²/dt²), derived symbolically."""
    names = dict(FUNCTIONS)
    names.update({k: sympy.Float(v) for k, v in params.items()})
    pending = dict(lets)
    while pending:  # lets in any order: resolve those whose names are all known
        progress = False
        for name, source in list(pending.items()):
            try:
                names[name] = parse(source, names)
            except (sympy.SympifyError, TypeError, NameError):
                continue
            if not (names[name].free_symbols - {T}):
                del pending[name]
                progress = True
            else:
                del names[name]
        if not progress:
            raise ValueError(f"cannot resolve lets {sorted(pending)}")
    out = []
    for source in sources:
        expr = parse(source, names)
        d1 = sympy.diff(expr, T)
        d2 = sympy.diff(d1, T)
        out.append(sympy.lambdify(T, [expr, d1, d2], "math"))
    return out


class Reference:
    def __init__(self, scenario):
        robots = scenario["robots"]
        shared = {"m": 1.0, "J": 1.0, "d": 0.05, "l": 0.1}
        shared.update(robots.get("params", {}))
        self.params = []
        x0, v0 = [], []
        for r in robots["initial"]:
            p = dict(shared)
            p.update({k: r[k] for k in ("m", "J", "d", "l") if k in r})
            self.params.append(p)
            x0 += [r.get("x", 0.0), r.get("y", 0.0), r.get("theta", 0.0)]
            v0 += [r.get("vx", 0.0), r.get("vy", 0.0), r.get("omega", 0.0)]
        self.nodes = len(self.params)
        # The plant: each robot's model values, then plant.params, then its plant.robots entry.
        plant = scenario.get("plant", {})
        self.plant_params = []
        for i, p in enumerate(self.params):
            q = dict(p)
            q.update(plant.get("params", {}))
            for entry in plant.get("robots", []):
                if entry["robot"] == i:
                    q.update({k: entry[k] for k in ("m", "J", "d", "l") if k in entry})
            self.plant_params.append(q)
        self.torque_limit = scenario.get("actuation", {}).get("torque_limit")
        self.robust = "plant" in scenario or "disturbance" in scenario or self.torque_limit
        self.dof = 3 * self.nodes
        self.state0 = np.array(x0 + v0, dtype=float)

        # L̄ (21): row 0 zero; follower i: l̄ᵢᵢ = Σⱼaᵢⱼ + bᵢ₀, l̄ᵢⱼ = −aᵢⱼ, l̄ᵢ₀ = −bᵢ₀.
        adjacency = np.zeros((self.nodes, self.nodes))
        topology = scenario["topology"]
        for e in topology.get("edges", []):
            adjacency[e["to"], e["from"]] += e["weight"]
        for link in topology.get("leader", []):
            adjacency[link["to"], 0] += link["weight"]
        self.adjacency = adjacency
        laplacian_bar = np.diag(adjacency.sum(axis=1)) - adjacency
        eye3 = np.eye(3)
        self.A = np.kron(laplacian_bar, eye3)
        self.A_bar = np.kron(laplacian_bar + np.eye(self.nodes), eye3)
        self.A_pinv = np.linalg.pinv(self.A, rcond=1e-12)
        self.N1 = np.eye(self.dof) - self.A_pinv @ self.A

        formation = scenario["formation"]
        params = formation.get("params", {})
        lets = formation.get("let", {})
        self.h = compile_expressions([s for hi in formation["h"] for s in hi], params, lets)
        leader = scenario.get("leader")
        self.reference_mode = leader is not None and leader.get("mode", "reference") == "reference"
        self.leader_q = compile_expressions(leader["q"], params, lets) if self.reference_mode else []
        force = scenario.get("disturbance", {}).get("force", ["0", "0", "0"])
        self.disturbance = [compile_expressions(force, {**params, "i": i}, lets)
                            for i in range(self.nodes)]

        gains = scenario["gains"]
        self.alpha, self.beta = gains["alpha"], gains["beta"]
        self.gamma1, self.gamma2 = gains.get("gamma1", 1.0), gains.get("gamma2", 1.0)
        self.alpha_leader = leader.get("alpha", self.alpha) if self.reference_mode else None
        self.beta_leader = leader.get("beta", self.beta) if self.reference_mode else None

        region = scenario.get("region")
        self.region = region
        self.enforced = region is not None and region.get("enforce", True)
        sim = scenario["sim"]
        self.t_end = sim["t_end"]
        self.dt_out = sim.get("dt_out", 0.1)
        self.control_dt = sim.get("control_dt", 0.01)
        self.wheels = sim.get("actuation", "ideal") == "wheels"

    # ---- references -------------------------------------------------------------------
    def references(self, t):
        h = np.zeros((3, self.dof))  # rows: h, ḣ, ḧ; h₀ = 0
        for k, f in enumerate(self.h):
            h[:, 3 + k] = f(t)
        leader = np.array([f(t) for f in self.leader_q]).T if self.reference_mode else None
        return h, leader

    # ---- robot model (§2.3) -----------------------------------------------------------
    def mass_and_force(self, q, q_dot, params=None):
        M = np.zeros((self.dof, self.dof))
        F = np.zeros(self.dof)
        for i, p in enumerate(params or self.params):
            th = q[3 * i + 2]
            xd, yd, thd = q_dot[3 * i: 3 * i + 3]
            m, J, d, l = p["m"], p["J"], p["d"], p["l"]
            M[3 * i: 3 * i + 3, 3 * i: 3 * i + 3] = [
                [m * d * math.cos(th), m * d * math.sin(th), 0.0],
                [0.0, 0.0, J * d / l],
                [math.sin(th), -math.cos(th), 0.0]]
            F[3 * i: 3 * i + 3] = [m * d * thd * (math.sin(th) * xd - math.cos(th) * yd), 0.0,
                                   -thd * (math.cos(th) * xd + math.sin(th) * yd)]
        return M, F

    # ---- region (Theorem 2) -----------------------------------------------------------
    def region_active(self, q):
        if not self.enforced:
            return False
        inner = self.region["inner"]
        for i in range(self.nodes):
            x, y = q[3 * i], q[3 * i + 1]
            if not (inner["x"][0] <= x <= inner["x"][1] and inner["y"][0] <= y <= inner["y"][1]):
                return True
        return False

    def barrier(self, q, q_dot):
        """ξ, J = ∂ξ/∂q and J̇q̇ for every robot's x and y (2(n+1) rows)."""
        outer = self.region["outer"]
        rows = 2 * self.nodes
        xi, xi_jdot_qdot = np.zeros(rows), np.zeros(rows)
        J = np.zeros((rows, self.dof))
        for i in range(self.nodes):
            for axis, key in ((0, "x"), (1, "y")):
                lo, hi = outer[key]
                k = math.pi / (hi - lo)
                arg = k * (q[3 * i + axis] - 0.5 * (lo + hi))
                sec2 = 1.0 / math.cos(arg) ** 2
                row = 2 * i + axis
                xi[row] = math.tan(arg)
                J[row, 3 * i + axis] = k * sec2
                xi_jdot_qdot[row] = 2 * k * k * sec2 * math.tan(arg) * q_dot[3 * i + axis] ** 2
        return xi, J, xi_jdot_qdot

    # ---- the constraint stack (DESIGN §2) ------------------------------------------------
    def stack(self, t, q, q_dot, active):
        M, F = self.mass_and_force(q, q_dot)
        a = np.linalg.solve(M, F)
        h, leader = self.references(t)
        zeta = -self.alpha * (q_dot - h[1]) - self.beta * (q - h[0])
        b = self.A @ h[2] + self.A_bar @ self.A @ zeta
        a_ce = self.A_pinv @ (b - self.A @ a)
        a_ci = np.zeros(self.dof)
        N12 = self.N1
        if active:
            xi, J, jdot_qdot = self.barrier(q, q_dot)
            p1 = jdot_qdot + J @ (a + a_ce)
            p2 = J @ self.N1
            p2_pinv = np.linalg.pinv(p2, rcond=1e-10)
            r = -p2_pinv @ (p1 + self.gamma1 * (J @ q_dot) + self.gamma2 * xi)
            a_ci = self.N1 @ r
            N12 = self.N1 @ (np.eye(self.dof) - p2_pinv @ p2)
        a_l = np.zeros(self.dof)
        if self.reference_mode:
            E0 = np.zeros((3, self.dof))
            E0[:, :3] = np.eye(3)
            b3 = leader[2] - self.alpha_leader * (q_dot[:3] - leader[1]) \
                - self.beta_leader * (q[:3] - leader[0])
            q12 = a + a_ce + a_ci
            a_l = N12 @ np.linalg.pinv(E0 @ N12, rcond=1e-10) @ (b3 - E0 @ q12)
        a_c = a_ce + a_ci + a_l
        applied = np.zeros(2 * self.nodes)
        if self.robust:
            # M_p q̈ = F_p + Fᶜ_applied + F_d, Fᶜ = M aᶜ from the model.
            M_p, F_p = self.mass_and_force(q, q_dot, self.plant_params)
            q_ddot = np.zeros(self.dof)
            for i in range(self.nodes):
                s = slice(3 * i, 3 * i + 3)
                force = M[s, s] @ a_c[s]
                if self.wheels:
                    u = P_PINV @ force
                    if self.torque_limit:
                        u = np.clip(u, -self.torque_limit, self.torque_limit)
                    applied[2 * i: 2 * i + 2] = u
                    force = P @ u
                disturbance = np.array([f(t)[0] for f in self.disturbance[i]])
                q_ddot[s] = np.linalg.solve(M_p[s, s], F_p[s] + force + disturbance)
        elif self.wheels:
            q_ddot = a.copy()
            for i in range(self.nodes):
                s = slice(3 * i, 3 * i + 3)
                q_ddot[s] = np.linalg.solve(M[s, s], F[s] + P @ P_PINV @ (M[s, s] @ a_c[s]))
        else:
            q_ddot = a + a_c
        return q_ddot, M, a_ce + a_l, a_ci, applied

    def rhs(self, t, x, active):
        q, q_dot = x[: self.dof], x[self.dof:]
        return np.concatenate([q_dot, self.stack(t, q, q_dot, active)[0]])

    # ---- a run ----------------------------------------------------------------------------
    def frame_rows(self, t, x, active):
        q, q_dot = x[: self.dof], x[self.dof:]
        _, M, a_eq, a_in, applied = self.stack(t, q, q_dot, active)
        h, _ = self.references(t)
        rows = []
        for i in range(self.nodes):
            s = slice(3 * i, 3 * i + 3)
            e = np.zeros(3)  # (34), from differences
            for j in range(self.nodes):
                w = self.adjacency[i, j]
                if w:
                    e += w * ((q[s] - q[3 * j: 3 * j + 3]) - (h[0][s] - h[0][3 * j: 3 * j + 3]))
            u_ce = P_PINV @ (M[s, s] @ a_eq[s])
            u_ci = P_PINV @ (M[s, s] @ a_in[s])
            rows.append([t, i, *q[s], *q_dot[s], *e, np.linalg.norm(e), *u_ce, *u_ci,
                         1.0 if active else 0.0]
                        + (list(applied[2 * i: 2 * i + 2]) if self.torque_limit else []))
        return rows

    def samples(self, rtol=1e-11, atol=1e-12):
        frames = int(round(self.t_end / self.dt_out))
        per_frame = int(round(self.dt_out / self.control_dt)) if self.enforced else 1
        x = self.state0.copy()
        rows = []
        for k in range(frames + 1):
            t_frame = k * self.dt_out
            active = self.region_active(x[: self.dof])
            rows += self.frame_rows(t_frame, x, active)
            if k == frames:
                break
            for c in range(per_frame):
                t0 = k * self.dt_out + c * self.control_dt if self.enforced else t_frame
                t1 = (k * self.dt_out + (c + 1) * self.control_dt if c + 1 < per_frame
                      else (k + 1) * self.dt_out)
                active = self.region_active(x[: self.dof])
                sol = solve_ivp(self.rhs, (t0, t1), x, method="DOP853", rtol=rtol, atol=atol,
                                args=(active,))
                if not sol.success:
                    raise RuntimeError(f"integration failed at t = {t0}: {sol.message}")
                x = sol.y[:, -1]
        return rows


P = np.array([[1.0, 1.0], [1.0, -1.0], [0.0, 0.0]])
P_PINV = np.linalg.pinv(P)
