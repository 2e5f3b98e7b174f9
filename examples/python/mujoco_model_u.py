"""Model U in MuJoCo, judged by spinsat against the reference goldens.

An outside simulator, written from docs/physics.md §1–§3 and §5 and the fixture's
numbers, never from spinsat's models: the satellite a free body (its CoM the body origin,
J0 the fixture's), each IPS a cuboid pack on a MuJoCo hinge joint along x through
P_k = hinge_radius·e_k, with the joint's own spring (stiffness I_h·K, springref 0 = the
deployed pose) and damper (I_h·Ξ) — the hinge torque −I_h(Kα + Ξα̇) of §3.

*Locked until its release.* MuJoCo's equality constraints and joint limits are soft:
a pack held by them would leak. Here a locked pack has no joint at all — a child body
rigidly at its stowed pose α0 — and the model is rebuilt at each release instant with
that pack's hinge added, the state mapped (qpos, qvel of the joints already there
unchanged, the new hinge at α0 with zero relative rate: released without impulse, §1).
That is exact: the stowed pack *is* part of the satellite's rigid body until then.

F_d and M_d are MuJoCo's own accelerations of the satellite body (§3's identities):
F_d = m0·R0ᵀ·a0 and M_d = J0·ω̇0 + ω0 × J0·ω0, with a0 and ω̇0 from ``qacc`` of the
free joint (world-frame linear, body-frame angular) after ``mj_forward`` at each row.

Integrated by MuJoCo's RK4, the step chosen to land on every output row of the case.
Run it:  python examples/python/mujoco_model_u.py [case] [--damping-scale 1.01]
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import mujoco
import numpy as np
import spinsat


def _quat_x(angle: float) -> np.ndarray:
    return np.array([math.cos(angle / 2), math.sin(angle / 2), 0.0, 0.0])


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(v))


class ModelU:
    """Model U of a scenario as MuJoCo models, one per set of released hinges."""

    def __init__(self, scenario: spinsat.Scenario, case: str, damping_scale: float = 1.0,
                 stiffness_scale: float = 1.0):
        p = scenario.params()
        self.case = scenario.case(case)
        if self.case["model"] != "unfold":
            raise ValueError(f"case `{case}` is not a model-U case")
        sat, ips, u = p["satellite"], p["ips"], p["unfold"]
        self.n = ips["count"]
        self.m0 = sat["mass_kg"]
        self.j0 = np.asarray(sat["inertia_kg_m2"])
        self.q0 = np.asarray(sat["q0"])
        self.r0 = np.asarray(sat["position_m"])
        self.v0 = np.asarray(sat["velocity_m_s"])
        self.w0 = np.asarray(sat["omega0_rad_s"])
        self.alpha0 = u["stowed_angle_rad"]
        if self.case["latch"]:
            raise NotImplementedError("latched hinges (docs/physics.md §10) are not modelled here")
        L, w, th, d = u["pack_length_m"], u["pack_width_m"], u["pack_thickness_m"], \
            u["com_lever_m"]
        self.packs = []
        for k in range(self.n):
            # The case may change single IPS: mass, spring and damper scales (§10).
            entry = self.case["ips"][k] if k < len(self.case["ips"]) else {}
            m = entry.get("mass_kg") or ips["mass_kg"]
            # The cuboid's central inertia, principal axes x (hinge, length L), e_k (the
            # lever, width w), t_k (thickness th); I_h about the hinge line (§2).
            principal = m / 12.0 * np.array([w * w + th * th, L * L + th * th, L * L + w * w])
            i_h = float(principal[0] + m * d * d)
            phi = 2 * math.pi * k / self.n
            e = np.array([0.0, math.cos(phi), math.sin(phi)])
            t = np.cross([1.0, 0.0, 0.0], e)
            axes = np.column_stack([[1.0, 0.0, 0.0], e, t])
            self.packs.append({
                "mass": float(m),
                "hinge": u["hinge_radius_m"] * e,
                "com": d * e,
                "inertia": axes @ np.diag(principal) @ axes.T,  # in Bk (= B0 axes at α = 0)
                # §3: the hinge torque −I_h (K α + Ξ α̇) as MuJoCo's joint spring and damper.
                "k": i_h * u["stiffness_per_s2"] * entry.get("stiffness_scale", 1.0)
                * stiffness_scale,
                "c": i_h * u["damping_per_s"] * entry.get("damping_scale", 1.0) * damping_scale,
            })
        self.release = [float(x) for x in self.case["release_times_s"]]

    def xml(self, released: frozenset[int]) -> str:
        bodies = []
        for k, pk in enumerate(self.packs):
            j = pk["inertia"]
            full = [j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[0, 2], j[1, 2]]
            if k in released:
                joint = (f'<joint name="hinge{k + 1}" type="hinge" axis="1 0 0" pos="0 0 0" '
                         f'stiffness="{float(pk["k"])!r}" springref="0" '
                         f'damping="{float(pk["c"])!r}"/>')
                quat = _quat_x(0.0)
            else:
                joint = ""  # locked: rigid at its stowed pose
                quat = _quat_x(self.alpha0)
            bodies.append(
                f'<body name="ips{k + 1}" pos="{_fmt(pk["hinge"])}" quat="{_fmt(quat)}">'
                f'{joint}<inertial pos="{_fmt(pk["com"])}" mass="{pk["mass"]!r}" '
                f'fullinertia="{_fmt(full)}"/></body>')
        j0 = self.j0
        return f"""<mujoco model="spinsat model U">
  <option gravity="0 0 0" integrator="RK4" timestep="1e-4"/>
  <worldbody>
    <body name="sat">
      <freejoint name="sat"/>
      <inertial pos="0 0 0" mass="{self.m0!r}"
        fullinertia="{_fmt([j0[0, 0], j0[1, 1], j0[2, 2], j0[0, 1], j0[0, 2], j0[1, 2]])}"/>
      {''.join(bodies)}
    </body>
  </worldbody>
</mujoco>"""

    def simulate(self, max_step_s: float = 1e-3) -> dict[str, np.ndarray]:
        """The case's rows in the trajectory format (docs/format.md), as columns."""
        times = np.asarray(self.case["output_times_s"])
        n = self.n
        cols = {name: np.empty(len(times)) for name in _names(n)}
        released: frozenset[int] = frozenset()
        model = data = None
        sat_w = np.empty(3)

        def rebuild(now: frozenset[int], t: float):
            nonlocal model, data
            new_model = mujoco.MjModel.from_xml_string(self.xml(now))
            new_data = mujoco.MjData(new_model)
            if data is None:
                new_data.qpos[:3] = self.r0
                new_data.qpos[3:7] = self.q0
                new_data.qvel[:3] = self.v0
                new_data.qvel[3:6] = self.w0
            else:
                new_data.qpos[:7] = data.qpos[:7]
                new_data.qvel[:6] = data.qvel[:6]
            for k in now:
                jn = new_model.joint(f"hinge{k + 1}")
                if k in released:
                    jo = model.joint(f"hinge{k + 1}")
                    new_data.qpos[jn.qposadr[0]] = data.qpos[jo.qposadr[0]]
                    new_data.qvel[jn.dofadr[0]] = data.qvel[jo.dofadr[0]]
                else:
                    new_data.qpos[jn.qposadr[0]] = self.alpha0
                    new_data.qvel[jn.dofadr[0]] = 0.0
            new_data.time = t
            model, data = new_model, new_data

        def due(t: float) -> frozenset[int]:
            return frozenset(k for k, tr in enumerate(self.release)
                             if tr <= t + 1e-12 and math.isfinite(tr))

        t = float(times[0])
        rebuild(due(t), t)
        released = due(t)
        vel = np.empty(6)
        for i, t_row in enumerate(times):
            # Integrate to t_row in equal RK4 steps no longer than max_step_s, stopping at
            # every release on the way (no step straddles one).
            while t < t_row - 1e-15:
                nxt = min([t_row] + [tr for tr in self.release if t + 1e-15 < tr < t_row])
                steps = max(1, math.ceil((nxt - t) / max_step_s - 1e-9))
                model.opt.timestep = (nxt - t) / steps
                for _ in range(steps):
                    mujoco.mj_step(model, data)
                t = nxt
                data.time = t
                now = due(t)
                if now != released:
                    rebuild(now, t)
                    released = now
            mujoco.mj_forward(model, data)
            q = data.qpos
            sat_w[:] = data.qvel[3:6]
            row = [t_row, *q[:3], *data.qvel[:3], *q[3:7], *sat_w]
            r0 = data.xmat[model.body("sat").id].reshape(3, 3)
            for k in range(n):
                b = model.body(f"ips{k + 1}").id
                mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, b, vel, 0)
                rk = data.xmat[b].reshape(3, 3)
                row += [*data.xipos[b], *vel[3:], *data.xquat[b], *(rk.T @ vel[:3])]
            alphas = []
            for k in range(n):
                if k in released:
                    jt = model.joint(f"hinge{k + 1}")
                    alphas.append((data.qpos[jt.qposadr[0]], data.qvel[jt.dofadr[0]]))
                else:
                    alphas.append((self.alpha0, 0.0))
            for a, ad in alphas:
                row += [a, ad]
            a0 = data.qacc[:3]
            dw = data.qacc[3:6]
            fd = self.m0 * (r0.T @ a0)
            md = self.j0 @ dw + np.cross(sat_w, self.j0 @ sat_w)
            e_spring = sum(0.5 * pk["k"] * a * a for pk, (a, _) in zip(self.packs, alphas))
            row += [*fd, *md, e_spring]
            for name, x in zip(cols, row):
                cols[name][i] = x
        return cols


def _names(n: int) -> list[str]:
    """The column order of docs/format.md for n IPS with hinges."""
    body = ["rx", "ry", "rz", "vx", "vy", "vz", "qw", "qx", "qy", "qz", "wx", "wy", "wz"]
    names = ["t"] + [f"sat_{f}" for f in body]
    for k in range(1, n + 1):
        names += [f"ips{k}_{f}" for f in body]
    for k in range(1, n + 1):
        names += [f"alpha{k}", f"alpha{k}_dot"]
    return names + ["fd_x", "fd_y", "fd_z", "md_x", "md_y", "md_z", "e_spring"]



def simulate(case: str = "unfold-te0.01", damping_scale: float = 1.0,
             max_step_s: float = 1e-3, scenario: spinsat.Scenario | None = None):
    """MuJoCo's trajectory of ``case`` as a pandas DataFrame (a dict without pandas)."""
    cols = ModelU(scenario or spinsat.Scenario(), case, damping_scale).simulate(max_step_s)
    try:
        import pandas as pd
    except ImportError:
        return cols
    return pd.DataFrame(cols, copy=False)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", nargs="?", default="unfold-te0.01")
    ap.add_argument("--damping-scale", type=float, default=1.0,
                    help="factor on the hinge damper (1.01: the 1 %% error)")
    ap.add_argument("--max-step", type=float, default=1e-3, help="largest RK4 step, s")
    ap.add_argument("--csv", help="also write the trajectory CSV here")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    df = simulate(args.case, args.damping_scale, args.max_step)
    wall = time.perf_counter() - start
    if args.csv:
        spinsat.Trajectory(dict(df.items()) if hasattr(df, "items") else df).to_csv(args.csv)
    v = spinsat.compare(df, case=args.case, label="MuJoCo")
    print(f"MuJoCo {mujoco.__version__}, RK4 steps ≤ {args.max_step:g} s, "
          f"{len(df['t'])} rows in {wall:.2f} s\n")
    print(v.markdown)
    return 0 if v.passed else 1


if __name__ == "__main__":
    sys.exit(main())
