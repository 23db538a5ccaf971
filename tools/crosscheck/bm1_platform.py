"""Independent, straightforward BM1 (1 DOF DBIP, constant xdot) on a moving surface: a numpy
cross-check of stride's Rust solver (docs/findings.md, "Moving surface"), written from the
thesis and docs/models.md, not from the Rust code.

Thesis Eqs. 18-28, 32-38 with the docs/models.md conventions:
  * leg = force vector foot -> CoM, L = |CoM - foot|, Ldot = d/dt L (foot vertical velocity
    ydot enters), axial force P = -(k (L - Lp) + c Ldot), c = alpha c_leg (leading),
    (1 - alpha) c_leg (trailing), vertical GRF = P sin(theta) = P (z - y)/L.
  * alpha (Eq. 20) = (Lt - Lt0)/(Lp - Lt0) clipped to [0, 1]; alpha = 1 in single support.
  * t = 0 is a TD, DS while Lt < Lp; TO when Lt >= Lp.
  * fixed step length: after the CoM passes the leading foot, TD when the distance from the CoM
    to (x_l + d_s, y) falls to Lp.  fixed attack angle: TD when z - y <= Lp sin(theta0).
  * surface y(t) = dmax sin(2 pi f t + phi), dmax = a/(2 pi f)^2 (Eqs. 34-35).

Variant switches (for the convention hunt) are keyword arguments of simulate().
RK4 at dt, events located by bisection on the step length (re-integrating from the start of the
step), GRF sampled on the (slightly non-uniform) grid, Fourier over whole TD-to-TD steps.
"""
import math
import numpy as np

G = 9.81


def simulate(m=71.7, fs=1.61, v=0.93, Lp=1.16, k=18660.0, xi=0.127, th0_deg=72.1, zd0=-0.203,
             acc=0.0, f=1.61, phi_deg=0.0, T=30.0, dt=1e-3, placement="fsl",
             # variants
             ydot_in_eom=True,      # damper uses d/dt of L including ydot in the equation of motion
             ydot_in_grf=True,      # ... and in the reported GRF
             z0_rel=True,           # z(0) = y(0) + Lp sin th0 (True) or Lp sin th0 absolute
             td_surface=True,       # TD test uses surface height y (True) or 0
             locate=True, g=G, yd_sign=1.0, amp_scale=1.0):
    th0 = math.radians(th0_deg)
    ds = v / fs
    c_leg = 2 * xi * math.sqrt(k * m)
    dmax = amp_scale * acc / (2 * math.pi * f) ** 2 if acc else 0.0
    w = 2 * math.pi * f
    ph = math.radians(phi_deg)

    def y(t):
        return dmax * math.sin(w * t + ph)

    def yd(t):
        return dmax * w * math.cos(w * t + ph)

    # legs: list of dict(xf, role)  role 'l' leading, 't' trailing
    xl = Lp * math.cos(th0)
    xt = xl - ds
    st = {"xl": xl, "xt": xt, "ds": True}  # ds = double support flag
    z = (y(0.0) if z0_rel else 0.0) + Lp * math.sin(th0)
    zd = zd0
    t = 0.0
    Lt0 = math.hypot(0.0 - xt, z - y(0.0))

    def leg(xf, t, x, z, zd, c, use_yd):
        yy = y(t)
        rx, rz = x - xf, z - yy
        L = math.hypot(rx, rz)
        Ld = (rx * v + rz * (zd - (yd_sign * yd(t) if use_yd else 0.0))) / L
        P = -(k * (L - Lp) + c * Ld)
        return P * rz / L, L

    def alpha(t, z):
        if not st["ds"]:
            return 1.0
        x = v * t
        Lt = math.hypot(x - st["xt"], z - y(t))
        a = (Lt - Lt0) / (Lp - Lt0)
        return min(1.0, max(0.0, a))

    def forces(t, z, zd, use_yd):
        x = v * t
        a = alpha(t, z)
        Fl, _ = leg(st["xl"], t, x, z, zd, a * c_leg, use_yd)
        F = Fl
        if st["ds"]:
            Ft, _ = leg(st["xt"], t, x, z, zd, (1 - a) * c_leg, use_yd)
            F += Ft
        return F

    def feet(t, z, zd, use_yd):
        x = v * t
        a = alpha(t, z)
        out = {st["xl"]: leg(st["xl"], t, x, z, zd, a * c_leg, use_yd)[0]}
        if st["ds"]:
            out[st["xt"]] = leg(st["xt"], t, x, z, zd, (1 - a) * c_leg, use_yd)[0]
        return out

    def rhs(t, s):
        return np.array([s[1], -g + forces(t, s[0], s[1], ydot_in_eom) / m])

    def rk4(t, s, h):
        k1 = rhs(t, s)
        k2 = rhs(t + h / 2, s + h / 2 * k1)
        k3 = rhs(t + h / 2, s + h / 2 * k2)
        k4 = rhs(t + h, s + h * k3)
        return s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def event(t, s):
        """returns 'TO', 'TD' or None for a state (t, s) under the current phase."""
        x = v * t
        z = s[0]
        ysurf = y(t) if td_surface else 0.0
        if st["ds"]:
            Lt = math.hypot(x - st["xt"], z - y(t))
            if Lt >= Lp:
                return "TO"
            return None
        if placement == "fsl":
            if x >= st["xl"]:
                xp = st["xl"] + st["ds_len"]
                if math.hypot(xp - x, z - ysurf) <= Lp:
                    return "TD"
        else:
            if x >= st["xl"] and z - ysurf <= Lp * math.sin(th0):
                return "TD"
        return None

    st["ds_len"] = ds
    s = np.array([z, zd])
    ts, Fs = [0.0], [forces(0.0, z, zd, ydot_in_grf)]
    foot = [feet(0.0, z, zd, ydot_in_grf)]
    tds = [0.0]
    ztd = [z - y(0.0)]
    zdtd = [zd]
    while t < T - 1e-12:
        h = min(dt, T - t)
        s1 = rk4(t, s, h)
        ev = event(t + h, s1)
        if ev is not None:
            if locate:
                lo, hi = 0.0, h
                for _ in range(40):
                    mid = 0.5 * (lo + hi)
                    if event(t + mid, rk4(t, s, mid)) == ev:
                        hi = mid
                    else:
                        lo = mid
                h = hi
                s1 = rk4(t, s, h)
            t += h
            s = s1
            if ev == "TO":
                st["ds"] = False
            else:
                x = v * t
                if placement == "fsl":
                    newl = st["xl"] + st["ds_len"]
                else:
                    ysurf = y(t) if td_surface else 0.0
                    newl = x + math.sqrt(max(Lp ** 2 - (s[0] - ysurf) ** 2, 0.0))
                st["xt"], st["xl"] = st["xl"], newl
                st["ds"] = True
                Lt0 = math.hypot(x - st["xt"], s[0] - y(t))
                tds.append(t)
                ztd.append(s[0] - y(t))
                zdtd.append(s[1])
        else:
            t += h
            s = s1
        ts.append(t)
        Fs.append(forces(t, s[0], s[1], ydot_in_grf))
        foot.append(feet(t, s[0], s[1], ydot_in_grf))
    return dict(t=np.array(ts), F=np.array(Fs), td=np.array(tds), ztd=np.array(ztd),
                zdtd=np.array(zdtd), foot=foot, m=m, g=g, dmax=dmax, f=f, ph=ph, w=w)


def dlf(res, transient=5.0, H=4, freq=None, end=None):
    """DLF_h over whole TD-to-TD steps after the transient. freq=None -> step rate from TDs."""
    t, F, td = res["t"], res["F"], res["td"]
    sel = td[td >= transient - 1e-9]
    if end is not None:
        sel = sel[sel <= end + 1e-9]
    ta, tb = sel[0], sel[-1]
    n = len(sel) - 1
    fs = n / (tb - ta)
    mask = (t >= ta - 1e-12) & (t <= tb + 1e-12)
    tt, FF = t[mask], F[mask]
    T = tt[-1] - tt[0]
    f0 = fs if freq is None else freq
    out = []
    for h in range(1, H + 1):
        e = np.exp(-2j * math.pi * h * f0 * tt)
        c = np.trapezoid(FF * e, tt) * 2 / T
        out.append(abs(c) / (res["m"] * res["g"]))
    # surface phase at steady TDs (circular mean)
    phs = (res["w"] * sel + res["ph"])
    mph = math.degrees(math.atan2(np.mean(np.sin(phs)), np.mean(np.cos(phs)))) % 360
    return dict(fs=fs, steps=n, dlf=out, td_phase=mph, Fmax=FF.max())


def main():
    """Table 40 set 1 on the 1.61 Hz platform, fixed step length: DLF1 and TD phase per case."""
    base = dlf(simulate())
    print(f"rigid: DLF1 {base['dlf'][0]:.4f}  f_s {base['fs']:.4f} Hz")
    for a in (0.5, 1.0, 1.5):
        for p in (0, 90, 180, 270):
            d = dlf(simulate(acc=a, phi_deg=p))
            change = 100 * (d["dlf"][0] / base["dlf"][0] - 1)
            print(f"a {a} m/s2, phase {p:3d}: DLF1 {d['dlf'][0]:.4f} ({change:+.0f} %), "
                  f"TD phase {d['td_phase']:.1f}, f_s {d['fs']:.4f}")


if __name__ == "__main__":
    main()
