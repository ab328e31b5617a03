"""fsmc's JSBSim bridge (docs/jsbsim.md): one JSBSim aircraft driven over pipes.

Started as `python3 bridge.py AIRCRAFT`; it answers one text line, `ready
<json>` (the aircraft's mass, surface travel, engines) or `error <message>`
(`nojsbsim` when the module is missing, `unknown <matches>` for an unknown
aircraft), then speaks a binary protocol of little-endian f64 frames:

  request  = op (1 byte) + N f64, N fixed per op
  'I' (start, 26 f64): trim flag, airspeed [m/s], north, east, down [m],
      heading [rad], wind n, e, d [m/s], mass change [kg], turbulence σ_w
      [m/s] (0: none), severity index, seed, dt [s], 12-state start
      (pn pe pd u v w φ θ ψ p q r) used when the trim flag is 0
  'S' (step, 8 f64): δe, δa, δr [rad], δt [0, 1], gust n, e, d [m/s],
      number of JSBSim steps
  'M' (several steps, 2 + 4 m f64): m, the number of JSBSim steps of each,
      then m times δe, δa, δr [rad], δt [0, 1] (no gust): the plant steps
      up to the controller's next run, whose commands the flight loop knows
      ahead; answered by m replies, one per step, as if by m 'S' requests
      (an error stops them: the replies before it, then its own)
  'Q' (quit, 0 f64)
  reply    = status f64 (0 ok, 1 non-finite state, 2 error: a text line
      follows) + 22 f64: pn pe pd u v w φ θ ψ p q r Va α β vn ve vd and the
      surfaces δe δa δr [rad] and the throttle as JSBSim holds them; a
      start's reply adds 4 more, its trim's δe δa δr [rad] and δt.

`python3 bridge.py AIRCRAFT --import V H` instead answers one line,
`import <json>`: the aircraft probed around JSBSim's trim at V [m/s], H [m]
for `fsmc plant import` (docs/jsbsim.md "Plant import").

Units and frames are the project's (docs/model.md §1): SI, NED position from
the start point on a flat tangent plane, body velocities over the ground,
Euler angles and body rates relative to the rotating Earth.
"""
import json
import math
import os
import struct
import sys

FT = 0.3048
LB = 0.45359237
STATE = 22
# WGS84, JSBSim's default planet.
A_WGS84 = 6378137.0
E2_WGS84 = 6.69437999014e-3
SURFACES = {
    "elevator": ["fcs/elevator-pos-rad"],
    "aileron": ["fcs/left-aileron-pos-rad", "fcs/right-aileron-pos-rad"],
    "rudder": ["fcs/rudder-pos-rad"],
}
# The state's reads, in the reply's order after the position.
READS = [
    "velocities/u-fps", "velocities/v-fps", "velocities/w-fps",
    "attitude/phi-rad", "attitude/theta-rad", "attitude/psi-rad",
    "velocities/p-rad_sec", "velocities/q-rad_sec", "velocities/r-rad_sec",
    "velocities/vt-fps", "aero/alpha-rad", "aero/beta-rad",
    "velocities/v-north-fps", "velocities/v-east-fps", "velocities/v-down-fps",
]
TRIMS = ["fcs/pitch-trim-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/yaw-trim-cmd-norm"]
# A step's reply: its status and its state.
REPLY = struct.Struct(f"<{STATE + 1}d")


def status_of(x):
    """0 for a finite state, 1 otherwise (a sum is NaN or infinite when a
    value is; the Rust side checks every value itself)."""
    total = sum(x)
    return 0.0 if total - total == 0.0 else 1.0


def error(out, err):
    """An error reply: status 2 and the message on one line."""
    out.append(struct.pack("<d", 2.0) + (str(err).replace("\n", " ") + "\n").encode())


def quiet():
    """JSBSim prints to fd 1 and 2; the protocol gets a private copy of fd 1."""
    proto = os.fdopen(os.dup(1), "wb", buffering=0)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.dup2(null, 2)
    return proto


class Bridge:
    def __init__(self, jsbsim, name):
        self.jsbsim = jsbsim
        self.name = name
        self.fdm = None
        self.new_fdm()
        self.engines = self.fdm.get_propulsion().get_num_engines()
        self.points = self.fdm.get_property_manager().hasNode("inertia/pointmass-weight-lbs")
        self.point0 = self.fdm["inertia/pointmass-weight-lbs"] if self.points else 0.0
        self.travel = self.probe_travel()
        # After the probe's run_ic: with its tanks' fuel, as it flies.
        self.base_weight = self.fdm["inertia/weight-lbs"]

    def new_fdm(self):
        fdm = self.jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.disable_output()
        if not fdm.load_model(self.name):
            raise RuntimeError(f"JSBSim could not load aircraft '{self.name}'")
        self.fdm = fdm

    def set(self, name, value):
        self.fdm[name] = value

    def surface(self, axis):
        props = SURFACES[axis]
        if len(props) == 2:
            return 0.5 * (self.fdm[props[0]] - self.fdm[props[1]])
        return self.fdm[props[0]]

    def probe_travel(self):
        """Each surface's travel [rad] at cmd-norm −1 and +1 (its FCS output)."""
        fdm = self.fdm
        self.set("ic/h-sl-ft", 1000.0)
        self.set("ic/vt-fps", 60.0)
        fdm.run_ic()
        travel = {}
        for axis in SURFACES:
            ends = []
            for v in (-1.0, 1.0):
                self.set(f"fcs/{axis}-cmd-norm", v)
                for _ in range(200):
                    fdm.run()
                ends.append(abs(self.surface(axis)))
                self.set(f"fcs/{axis}-cmd-norm", 0.0)
            travel[axis] = ends
        return travel

    def info(self):
        return {
            "aircraft": self.name,
            "mass": self.base_weight * LB,
            "engines": self.engines,
            "travel": self.travel,
            "point_mass": self.points,
        }

    def norm(self, axis, rad):
        lo, hi = self.travel[axis]
        n = rad / hi if rad >= 0.0 else rad / lo if lo > 0.0 else 0.0
        return max(-1.0, min(1.0, n))

    def command(self, de, da, dr, dt):
        for node, axis, rad in zip(self.writes, SURFACES, (de, da, dr)):
            node.set_double_value(self.norm(axis, rad))
        for node in self.throttles:
            node.set_double_value(max(0.0, min(1.0, dt)))

    def steps(self, f, out):
        """The 'M' request: m plant steps of n JSBSim steps each, their
        replies appended to `out`; the gust is zero over all of them. The
        work of `step` and `command`, same operations, with the lookups
        hoisted out of the loop: this is the bridge's hot loop."""
        m, n = int(f[0]), int(f[1])
        for node in self.gusts:
            node.set_double_value(0.0)
        run = self.fdm.run
        ends = [self.travel[a] for a in SURFACES]
        writes = list(zip(self.writes, ends))
        throttles = self.throttles
        state = self.state
        pack = REPLY.pack
        for j in range(m):
            c = f[2 + 4 * j: 6 + 4 * j]
            try:
                for (node, (lo, hi)), rad in zip(writes, c):
                    v = rad / hi if rad >= 0.0 else rad / lo if lo > 0.0 else 0.0
                    node.set_double_value(max(-1.0, min(1.0, v)))
                dt = max(0.0, min(1.0, c[3]))
                for node in throttles:
                    node.set_double_value(dt)
                for _ in range(n):
                    run()
                x = state()
            except Exception as err:
                error(out, err)
                return
            out.append(pack(status_of(x), *x))

    def start(self, f):
        trim, va, n, e, d, psi = f[0:6]
        wind = f[6:9]
        dmass, sigma_w, severity, seed, dt = f[9:14]
        x = f[14:26]
        self.new_fdm()
        fdm = self.fdm
        fdm.set_dt(dt)
        self.set("simulation/randomseed", int(seed) % 2147483647)
        self.lat0, self.lon0, self.h0 = 0.0, 0.0, -d
        s2 = math.sin(self.lat0) ** 2
        self.rm = A_WGS84 * (1 - E2_WGS84) / (1 - E2_WGS84 * s2) ** 1.5
        self.rn = A_WGS84 / math.sqrt(1 - E2_WGS84 * s2)
        self.n0, self.e0 = n, e
        # The ground is the project's (docs/jsbsim.md): JSBSim's terrain far below.
        self.set("ic/terrain-elevation-ft", -3000.0)
        self.set("ic/lat-geod-deg", 0.0)
        self.set("ic/long-gc-deg", 0.0)
        self.set("ic/h-sl-ft", -d / FT)
        self.set("atmosphere/wind-north-fps", wind[0] / FT)
        self.set("atmosphere/wind-east-fps", wind[1] / FT)
        self.set("atmosphere/wind-down-fps", wind[2] / FT)
        if dmass != 0.0:
            if not self.points:
                raise RuntimeError("the aircraft has no point mass to change its mass by")
            self.set("inertia/pointmass-weight-lbs", self.point0 + dmass / LB)
        if trim:
            self.set("ic/psi-true-deg", math.degrees(psi))
            self.set("ic/vt-fps", va / FT)
            self.set("ic/gamma-deg", 0.0)
        else:
            self.set("ic/psi-true-deg", math.degrees(x[8]))
            self.set("ic/theta-deg", math.degrees(x[7]))
            self.set("ic/phi-deg", math.degrees(x[6]))
            for k, v in zip(["u", "v", "w"], x[3:6]):
                self.set(f"ic/{k}-fps", v / FT)
            for k, v in zip(["p", "q", "r"], x[9:12]):
                self.set(f"ic/{k}-rad_sec", v)
        fdm.run_ic()
        self.bind()
        self.set("propulsion/set-running", -1)
        for i in range(self.engines):
            self.set(f"fcs/mixture-cmd-norm[{i}]", 1.0)
        if trim:
            try:
                fdm.do_trim(1)
            except Exception as err:
                raise RuntimeError(
                    f"JSBSim's trim of {self.name} at {va:g} m/s, {-d:g} m failed ({err})"
                )
        if sigma_w > 0.0:
            # MIL-F-8785C low altitude: σ_w = 0.1 W20; JSBSim's Dryden (turb-type 3).
            self.set("atmosphere/turb-type", 3)
            self.set("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", 10.0 * sigma_w / FT)
            self.set("atmosphere/turbulence/milspec/severity", severity)
        self.trimmed = [
            self.surface("elevator"),
            self.surface("aileron"),
            self.surface("rudder"),
            fdm["fcs/throttle-cmd-norm"],
        ]
        # The trim's offsets must not stay under the controller's command.
        for t in TRIMS:
            self.set(t, 0.0)
        return self.state()

    def step(self, f):
        de, da, dr, dt, gn, ge, gd, n = f
        self.command(de, da, dr, dt)
        for node, g in zip(self.gusts, (gn, ge, gd)):
            node.set_double_value(g / FT)
        run = self.fdm.run
        for _ in range(int(n)):
            run()
        return self.state()

    def bind(self):
        """Property nodes of the step's reads and writes (several times
        faster than access by name)."""
        pm = self.fdm.get_property_manager()
        node = pm.get_node
        # Each read with its factor to SI (ft to m, or 1: exact).
        self.reads = [(node(n), FT if n.endswith("fps") else 1.0) for n in READS]
        self.surfaces = [[node(n) for n in SURFACES[a]] for a in SURFACES]
        self.writes = [node(f"fcs/{a}-cmd-norm") for a in SURFACES]
        self.throttles = [node(f"fcs/throttle-cmd-norm[{i}]") for i in range(self.engines)]
        self.gusts = [node(f"atmosphere/gust-{d}-fps") for d in ("north", "east", "down")]
        self.lat = node("position/lat-geod-rad")
        self.lon = node("position/long-gc-rad")
        self.h = node("position/h-sl-meters")
        self.thr = node("fcs/throttle-pos-norm")

    def state(self):
        lat = self.lat.get_double_value()
        lon = self.lon.get_double_value()
        x = [
            self.n0 + (lat - self.lat0) * (self.rm + self.h0),
            self.e0 + (lon - self.lon0) * (self.rn + self.h0) * math.cos(self.lat0),
            -self.h.get_double_value(),
        ]
        x += [n.get_double_value() * k for n, k in self.reads]
        for nodes in self.surfaces:
            if len(nodes) == 2:
                x.append(0.5 * (nodes[0].get_double_value() - nodes[1].get_double_value()))
            else:
                x.append(nodes[0].get_double_value())
        x.append(self.thr.get_double_value())
        return x


# --- plant import (`fsmc plant import`, docs/jsbsim.md "Plant import") ---

DEG = math.pi / 180.0
SLUG_FT2 = 14.5939029 * FT * FT
LBF = 4.44822162
SLUG_FT3 = 515.378818


def trim_frame(va, altitude):
    """The start request of a trim at `va` [m/s], `altitude` [m], north."""
    return [1.0, va, 0.0, 0.0, -altitude, 0.0] + [0.0] * 7 + [0.001] + [0.0] * 12


def fit(xs, ys):
    """Least-squares line y = a + b x: (a, b, RMS residual)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    a = my - b * mx
    res = math.sqrt(sum((y - a - b * x) ** 2 for x, y in zip(xs, ys)) / n)
    return a, b, res


class Probe:
    """JSBSim's aerodynamic forces and moments at chosen states (run_ic:
    no time passes, so α̇ = 0 and the q terms come without the α̇ terms)."""

    def __init__(self, bridge, va, altitude):
        self.b = bridge
        self.va, self.h = va, altitude
        bridge.start(trim_frame(va, altitude))
        fdm = bridge.fdm
        self.trim = {
            "alpha": fdm["aero/alpha-rad"],
            "elevator": bridge.trimmed[0],
            "aileron": bridge.trimmed[1],
            "rudder": bridge.trimmed[2],
            "throttle": bridge.trimmed[3],
            "thrust": self.thrust(),
        }
        self.s = fdm["metrics/Sw-sqft"] * FT * FT
        self.span = fdm["metrics/bw-ft"] * FT
        self.chord = fdm["metrics/cbarw-ft"] * FT
        self.rho = fdm["atmosphere/rho-slugs_ft3"] * SLUG_FT3
        self.g = fdm["accelerations/gravity-ft_sec2"] * FT

    def thrust(self):
        return sum(self.b.fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(self.b.engines)) * LBF

    def at(self, alpha=None, beta=0.0, p=0.0, q=0.0, r=0.0, de=None, da=None, dr=None):
        """Coefficients C_L, C_D, C_m, C_Y, C_l, C_n at the state (surfaces in rad)."""
        b, t = self.b, self.trim
        alpha = t["alpha"] if alpha is None else alpha
        fdm = b.fdm
        b.set("ic/vt-fps", self.va / FT)
        b.set("ic/alpha-rad", alpha)
        b.set("ic/beta-rad", beta)
        b.set("ic/theta-rad", alpha)
        b.set("ic/phi-rad", 0.0)
        for k, v in (("p", p), ("q", q), ("r", r)):
            b.set(f"ic/{k}-rad_sec", v)
        b.set("ic/h-sl-ft", self.h / FT)
        for tr in TRIMS:
            b.set(tr, 0.0)
        for axis, v in (("elevator", de), ("aileron", da), ("rudder", dr)):
            v = t[axis] if v is None else v
            b.set(f"fcs/{axis}-cmd-norm", b.norm(axis, v))
        fdm.run_ic()
        qs = fdm["aero/qbar-psf"] * LBF / (FT * FT) * self.s
        fx = fdm["forces/fbx-aero-lbs"] * LBF
        fy = fdm["forces/fby-aero-lbs"] * LBF
        fz = fdm["forces/fbz-aero-lbs"] * LBF
        a = fdm["aero/alpha-rad"]
        ca, sa = math.cos(a), math.sin(a)
        lift = (fx * sa - fz * ca) / qs
        drag = -(fx * ca + fz * sa) / qs
        mom = [fdm[f"moments/{k}-aero-lbsft"] * LBF * FT for k in ("l", "m", "n")]
        surf = [b.surface(x) for x in SURFACES]
        return {
            "C_L": lift, "C_D": drag, "C_Y": fy / qs,
            "C_l": mom[0] / (qs * self.span), "C_m": mom[1] / (qs * self.chord),
            "C_n": mom[2] / (qs * self.span),
            "alpha": a, "beta": fdm["aero/beta-rad"], "surfaces": surf,
        }


def sweep(probe, var, values, coefs, scale, key):
    """Fits each coefficient in `coefs` against `var` over `values`
    (normalised by `scale`): name → (value, residual, lo, hi, unit)."""
    rows = [probe.at(**{var: v}) for v in values]
    xs = [key(r, v) * scale for r, v in zip(rows, values)]
    out = {}
    for c in coefs:
        a, b, res = fit(xs, [r[c] for r in rows])
        out[c] = (a, b, res, min(xs), max(xs))
    return out


def propeller(bridge, va, trim):
    """The project's law T = A δt² − B Va² (docs/model.md §1) from thrust at
    throttle and airspeed pairs, the engine settled (3 s each): B from the
    slope of T over Va² at each throttle, A so that the law gives JSBSim's
    trim thrust at its trim throttle."""
    pts = []
    for dt in (0.5, 0.75, 1.0):
        group = []
        for v in (0.8 * va, va, 1.2 * va):
            bridge.start(trim_frame(va, bridge.h0))
            fdm = bridge.fdm
            bridge.set("ic/vt-fps", v / FT)
            fdm.run_ic()
            bridge.command(*bridge.trimmed[:3], dt)
            for _ in range(3000):
                fdm.run()
            thrust = sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(bridge.engines)) * LBF
            group.append((dt, fdm["velocities/vt-fps"] * FT, thrust))
        pts += group
    slopes = [fit([w * w for _, w, _ in g], [t for _, _, t in g])[1] for g in (pts[0:3], pts[3:6], pts[6:9])]
    b = -sum(slopes) / len(slopes)
    a = (trim["thrust"] + b * va * va) / trim["throttle"] ** 2
    res = math.sqrt(sum((t - a * d * d + b * w * w) ** 2 for d, w, t in pts) / len(pts))
    return a, b, res, pts


def envelope(bridge, va, altitude):
    """The airspeeds JSBSim trims at, on a grid from 0.5 V to 2 V, and the α
    of the slowest."""
    ok = []
    for k in range(10, 41):
        v = va * k / 20.0
        try:
            bridge.start(trim_frame(v, altitude))
            ok.append((v, bridge.fdm["aero/alpha-rad"]))
        except Exception:
            if ok:
                break
    return ok


def import_plant(bridge, va, altitude):
    """Everything `fsmc plant import` writes, as one JSON object: each
    coefficient with its fit residual and the range it was fitted over. The
    slopes are least-squares lines through JSBSim's coefficients over ±3° of
    α and β, ±0.3 rad/s of p, q, r and half of each surface's travel; the
    constant terms put the line through JSBSim's value at its trim, so the
    fitted plant trims where JSBSim does."""
    pr = Probe(bridge, va, altitude)
    t = pr.trim
    c2v, b2v = pr.chord / (2 * va), pr.span / (2 * va)
    d3 = 3 * DEG
    tr = bridge.travel
    rates = [0.1 * k for k in range(-3, 4)]
    lon, lat = ["C_L", "C_D", "C_m"], ["C_Y", "C_l", "C_n"]
    at_trim = pr.at()
    sweeps = [
        ("alpha", "alpha", [t["alpha"] + d3 * k / 3 for k in range(-3, 4)], lon, 1.0,
         lambda r, v: r["alpha"], "rad"),
        ("q", "q", rates, lon, c2v, lambda r, v: v, "q c/2Va"),
        ("delta_e", "de", [t["elevator"] + 0.5 * tr["elevator"][1] * k / 3 for k in range(-3, 4)],
         lon, 1.0, lambda r, v: r["surfaces"][0], "rad"),
        ("beta", "beta", [d3 * k / 3 for k in range(-3, 4)], lat, 1.0, lambda r, v: r["beta"], "rad"),
        ("p", "p", rates, lat, b2v, lambda r, v: v, "p b/2Va"),
        ("r", "r", rates, lat, b2v, lambda r, v: v, "r b/2Va"),
        ("delta_a", "da", [0.5 * tr["aileron"][1] * k / 3 for k in range(-3, 4)],
         lat, 1.0, lambda r, v: r["surfaces"][1], "rad"),
        ("delta_r", "dr", [0.5 * tr["rudder"][1] * k / 3 for k in range(-3, 4)],
         lat, 1.0, lambda r, v: r["surfaces"][2], "rad"),
    ]
    coefs = []
    slope = {}
    for name, var, values, cs, scale, key, unit in sweeps:
        for c, (a, b, res, lo, hi) in sweep(pr, var, values, cs, scale, key).items():
            slope[(c, name)] = b
            coefs.append([f"{c}_{name}", b, res, lo, hi, unit])
    # Constant terms through the trim point (α_t, β = 0, rates 0, trim surfaces).
    s_at = at_trim["surfaces"]
    for c in lon:
        c0 = at_trim[c] - slope[(c, "alpha")] * at_trim["alpha"] - slope[(c, "delta_e")] * s_at[0]
        coefs.append([f"{c}_0", c0, 0.0, at_trim["alpha"], at_trim["alpha"], "rad"])
    # The project's trim is symmetric (no propeller torque, δa = δr = 0): the
    # lateral constants are 0, and what JSBSim has there is reported.
    for c in lat:
        c0 = at_trim[c] - slope[(c, "delta_a")] * s_at[1] - slope[(c, "delta_r")] * s_at[2]
        coefs.append([f"{c}_0", 0.0, abs(c0), 0.0, 0.0, "symmetric"])
    fdm = bridge.fdm
    info = {
        "aircraft": bridge.name,
        "airspeed": va,
        "altitude": altitude,
        "mass": fdm["inertia/mass-slugs"] * 14.5939029,
        "gravity": pr.g,
        # JSBSim's ixz is −∫xz dm (its inertia matrix holds +ixz off the
        # diagonal); the project's Jxz is ∫xz dm (docs/model.md §1).
        "inertia": [fdm["inertia/ixx-slugs_ft2"] * SLUG_FT2, fdm["inertia/iyy-slugs_ft2"] * SLUG_FT2,
                    fdm["inertia/izz-slugs_ft2"] * SLUG_FT2, -fdm["inertia/ixz-slugs_ft2"] * SLUG_FT2],
        "geometry": [pr.s, pr.span, pr.chord],
        "rho": pr.rho,
        "trim": t,
        "travel": tr,
        "coefficients": coefs,
    }
    a, b, res, pts = propeller(bridge, va, t)
    info["propeller"] = {"a": a, "b": b, "residual": res,
                         "max_thrust": max(p[2] for p in pts), "points": pts}
    info["envelope"] = envelope(bridge, va, altitude)
    return info


def main():
    proto = quiet()
    name = sys.argv[1] if len(sys.argv) > 1 else ""

    def line(text):
        proto.write((text + "\n").encode())

    # The jsbsim module imports numpy, whose OpenBLAS would start a thread per
    # core that spins beside the campaign's workers; JSBSim does not use it.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        import jsbsim
    except ImportError:
        line("error nojsbsim")
        return
    root = jsbsim.get_default_root_dir()
    known = sorted(
        d for d in os.listdir(os.path.join(root, "aircraft"))
        if os.path.isfile(os.path.join(root, "aircraft", d, d + ".xml"))
    )
    if name not in known:
        low = name.lower()
        near = [k for k in known if low and (low in k.lower() or k.lower() in low)]
        line("error unknown " + json.dumps({"matches": near or known}))
        return
    try:
        bridge = Bridge(jsbsim, name)
    except Exception as err:
        line("error load " + str(err).replace("\n", " "))
        return
    if len(sys.argv) == 5 and sys.argv[2] == "--import":
        try:
            out = import_plant(bridge, float(sys.argv[3]), float(sys.argv[4]))
        except Exception as err:
            line("error import " + str(err).replace("\n", " "))
            return
        line("import " + json.dumps(out))
        return
    line("ready " + json.dumps(bridge.info()))
    inp = sys.stdin.buffer
    sizes = {b"I": 26, b"S": 8, b"Q": 0}
    while True:
        op = inp.read(1)
        if not op or op == b"Q":
            return
        out = []
        if op == b"M":
            head = inp.read(16)
            if len(head) < 16:
                return
            m = int(struct.unpack("<2d", head)[0])
            raw = inp.read(32 * m)
            if len(raw) < 32 * m:
                return
            bridge.steps(struct.unpack("<2d", head) + struct.unpack(f"<{4 * m}d", raw), out)
            proto.write(b"".join(out))
            continue
        n = sizes.get(op)
        if n is None:
            error(out, f"unknown request {op!r}")
            proto.write(out[0])
            return
        raw = inp.read(8 * n)
        if len(raw) < 8 * n:
            return
        f = struct.unpack(f"<{n}d", raw)
        try:
            x = bridge.start(f) if op == b"I" else bridge.step(f)
        except Exception as err:
            error(out, err)
            proto.write(out[0])
            continue
        status = status_of(x)
        if op == b"I":
            x = x + bridge.trimmed
        proto.write(struct.pack(f"<{len(x) + 1}d", status, *x))

if __name__ == "__main__":
    main()
