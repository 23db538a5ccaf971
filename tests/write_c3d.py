"""Write a walking-test record as C3D with the `c3d` package (an independent writer), and the
same record, rounded as the C3D file holds it, in stride's CSV form.

    python3 tests/write_c3d.py INPUT.csv OUT.c3d OUT.csv [--type4]

INPUT.csv is stride's CSV form (docs/records.md) at full precision: time_s at the analog rate,
fp<N>_fz_n and fp<N>_fx_n per plate (GRF on the foot, lab frame), marker <NAME>_x_m/_y_m/_z_m
on every k-th row. The walkway is 3 x 3 plates of 2.0 m (along x) by 0.4 m, plate 1 at
x 0..2 m, y 0.2..0.6 m, numbered row by row (1 2 3 / 4 5 6 / 7 8 9). Each plate is written as
a type 2 platform whose axes are x = lab x, y = -lab y, z = -lab z (down), so its channels
hold the force ON the plate in plate axes: Fx = -GRF_x, Fy = GRF_y = 0, Fz = GRF_z.
Points are written in mm as floats; analog in N (moments zero, in N mm). With --type4 the
plates are type 4 instead: their six channels hold raw volts, CAL^-1 (Fx Fy Fz Mx My Mz), and
FORCE_PLATFORM:CAL_MATRIX holds CAL (a full matrix with cross-talk), stored first index
fastest; the CSV twin then holds the forces of the type 2 form (the raw volts are rounded
to float32, not the forces). A column
<NAME>_mps2 (an accelerometer, m/s^2, every row) becomes an analog channel labelled NAME in
m/s2 after the plates' channels.
"""

import csv
import sys

import numpy as np
import c3d

PLATE_LENGTH_MM = 2000.0
PLATE_WIDTH_MM = 400.0

# A type 4 plate's calibration matrix (N/V, N mm/V): force and moment i = sum_j CAL[i][j] v_j.
CAL = np.array([
    [500.0, 5.0, -3.0, 0.2, 0.1, 0.0],
    [4.0, 500.0, 2.0, 0.0, 0.3, 0.1],
    [-6.0, 8.0, 1000.0, 0.5, -0.4, 0.2],
    [10.0, 0.0, 0.0, 300.0, 2.0, 0.0],
    [0.0, 12.0, 0.0, 1.0, 300.0, 0.0],
    [0.0, 0.0, 5.0, 0.0, 0.0, 200.0],
])


def plate_corners(n):
    """Corners (mm) of plate n (1-based): corner 1 in the plate's +x +y quadrant, then
    -x +y, -x -y, +x -y; plate y is -lab y."""
    row, col = divmod(n - 1, 3)
    x0, x1 = row * PLATE_LENGTH_MM, (row + 1) * PLATE_LENGTH_MM
    y_hi = 600.0 - col * PLATE_WIDTH_MM
    y_lo = y_hi - PLATE_WIDTH_MM
    # plate +y is lab -y: the plate's +y side is the lab's low-y side.
    return [(x1, y_lo, 0.0), (x0, y_lo, 0.0), (x0, y_hi, 0.0), (x1, y_hi, 0.0)]


def main(src, out_c3d, out_csv, type4=False):
    with open(src, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    col = {h: i for i, h in enumerate(header)}
    plates = sorted({int(h[2:].split("_")[0]) for h in header if h.startswith("fp")})
    markers = []
    for h in header:
        if h.endswith("_x_m"):
            markers.append(h[: -len("_x_m")])
    accels = [h[: -len("_mps2")] for h in header if h.endswith("_mps2")]
    marker_rows = [r for r in body if r[col[markers[0] + "_x_m"]] != ""]
    n = len(body)
    step = n // len(marker_rows)
    assert step * len(marker_rows) == n, "analog rows must be a whole multiple of marker rows"
    t = np.array([float(r[col["time_s"]]) for r in body])
    rate = round((n - 1) / (t[-1] - t[0]))
    f32 = np.float32

    # Analog: 6 channels per plate, float32 as C3D holds them.
    analog = np.zeros((6 * len(plates) + len(accels), n), dtype=np.float32)
    grf = {}
    for k, p in enumerate(plates):
        fz = np.array([float(r[col[f"fp{p}_fz_n"]]) for r in body]).astype(f32)
        fx = np.array([float(r[col[f"fp{p}_fx_n"]]) for r in body]).astype(f32)
        analog[6 * k + 0] = -fx
        analog[6 * k + 2] = fz
        grf[p] = (fz, fx)
        if type4:
            volts = np.linalg.solve(CAL, analog[6 * k:6 * k + 6].astype(np.float64))
            analog[6 * k:6 * k + 6] = volts.astype(f32)
    for k, name in enumerate(accels):
        analog[6 * len(plates) + k] = np.array([float(r[col[f"{name}_mps2"]]) for r in body]).astype(f32)
    points_mm = np.zeros((len(marker_rows), len(markers), 3), dtype=np.float32)
    for j, r in enumerate(marker_rows):
        for m, name in enumerate(markers):
            for a, axis in enumerate("xyz"):
                points_mm[j, m, a] = f32(float(r[col[f"{name}_{axis}_m"]]) * 1000.0)

    w = c3d.Writer(point_rate=rate / step, analog_rate=rate, point_scale=-1.0, point_units="mm  ")
    w.set_point_labels(markers)
    labels = []
    units = []
    for p in plates:
        labels += [f"Fx{p}", f"Fy{p}", f"Fz{p}", f"Mx{p}", f"My{p}", f"Mz{p}"]
        units += ["V"] * 6 if type4 else ["N", "N", "N", "Nmm", "Nmm", "Nmm"]
    labels += accels
    units += ["m/s2"] * len(accels)
    w.set_analog_labels(labels)
    w.set_analog_scales(np.ones(len(labels)))
    w.set_analog_offsets(np.zeros(len(labels), dtype=np.int16))
    w.analog_group.add_str("UNITS", "Channel units", "".join(u.ljust(4) for u in units), 4, len(units))
    fp = w.add_group(w.numeric_key_next, "FORCE_PLATFORM", "Force platforms")

    def array(name, desc, data, dims):
        # C3D dimensions run first-fastest: a C-ordered (N, 4, 3) array is dims [3, 4, N].
        fp.add_param(name, desc=desc, bytes_per_element=data.dtype.itemsize,
                     bytes=data.tobytes(), dimensions=dims)

    n_p = len(plates)
    array("USED", "Plates used", np.array(n_p, dtype=np.int16), [])
    array("TYPE", "Plate types", np.array([4 if type4 else 2] * n_p, dtype=np.int16), [n_p])
    if type4:
        # Element (i, j) at i + 6 j: a C-ordered array [plate][j][i].
        cal = np.array([CAL.T for _ in plates], dtype=np.float32)
        array("CAL_MATRIX", "Calibration matrices", cal, [6, 6, n_p])
    array("ZERO", "Zero frames", np.array([1, 0], dtype=np.int16), [2])
    corners = np.array([plate_corners(p) for p in plates], dtype=np.float32)
    array("CORNERS", "Corners (mm)", corners, [3, 4, n_p])
    array("ORIGIN", "Origins (mm)", np.zeros((n_p, 3), dtype=np.float32), [3, n_p])
    channels = np.array([[6 * k + c + 1 for c in range(6)] for k in range(n_p)], dtype=np.int16)
    array("CHANNEL", "Analog channels", channels, [6, n_p])

    frames = []
    for j in range(len(marker_rows)):
        pts = np.zeros((len(markers), 5), dtype=np.float32)
        pts[:, :3] = points_mm[j]
        frames.append((pts, analog[:, j * step:(j + 1) * step]))
    w.add_frames(frames)
    with open(out_c3d, "wb") as h:
        w.write(h)

    # The same record as the C3D file holds it, in the CSV form (m, N).
    with open(out_csv, "w", newline="") as f:
        out = csv.writer(f)
        head = ["time_s"]
        for p in plates:
            head += [f"fp{p}_fz_n", f"fp{p}_fx_n"]
        for name in markers:
            head += [f"{name}_{a}_m" for a in "xyz"]
        head += [f"{name}_mps2" for name in accels]
        out.writerow(head)
        for i in range(n):
            row = [repr(i / rate)]
            for p in plates:
                row += [repr(float(grf[p][0][i])), repr(float(grf[p][1][i]))]
            if i % step == 0:
                j = i // step
                for m in range(len(markers)):
                    row += [repr(float(points_mm[j, m, a]) / 1000.0) for a in range(3)]
            else:
                row += [""] * (3 * len(markers))
            row += [repr(float(analog[6 * len(plates) + k][i])) for k in range(len(accels))]
            out.writerow(row)


if __name__ == "__main__":
    main(*sys.argv[1:4], type4="--type4" in sys.argv[4:])
