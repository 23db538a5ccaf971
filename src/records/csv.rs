//! The plain CSV form of a walking-test record (docs/records.md "CSV form"): a `time_s`
//! column, `fp<N>_fz_n` and `fp<N>_fx_n` per plate (the GRF on the foot in the lab frame: up,
//! along the walkway), and `<MARKER>_x_m`, `_y_m`, `_z_m` per marker. Markers may be sampled
//! more slowly than forces: their cells are then empty on the rows in between.

use super::{Channel, Raw};
use crate::gaitlab::PlateForce;
use std::collections::BTreeMap;

/// Read a CSV record's text.
pub fn parse(text: &str) -> Result<Raw, String> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format!("its header cannot be read: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    let time = header
        .iter()
        .position(|h| h == "time_s")
        .ok_or("it has no `time_s` column")?;
    let mut plate_cols: BTreeMap<usize, [Option<usize>; 2]> = BTreeMap::new();
    let mut marker_cols: BTreeMap<String, [Option<usize>; 3]> = BTreeMap::new();
    let mut accel_cols: Vec<(String, usize)> = Vec::new();
    for (c, h) in header.iter().enumerate() {
        if let Some(rest) = h.strip_prefix("fp")
            && let Some((n, comp)) = rest.split_once('_')
            && let Ok(n) = n.parse::<usize>()
            && n > 0
        {
            match comp {
                "fz_n" => plate_cols.entry(n).or_default()[0] = Some(c),
                "fx_n" => plate_cols.entry(n).or_default()[1] = Some(c),
                other => {
                    return Err(format!(
                        "column `{h}`: unknown plate component or units `{other}` (fp<N>_fz_n or fp<N>_fx_n, in N)"
                    ));
                }
            }
            continue;
        }
        if c == time {
            continue;
        }
        if let Some(name) = h.strip_suffix("_mps2")
            && !name.is_empty()
        {
            accel_cols.push((name.to_string(), c));
            continue;
        }
        let (name, k) = match h
            .rsplit_once('_')
            .and_then(|(stem, unit)| stem.rsplit_once('_').map(|(name, axis)| (name, axis, unit)))
        {
            Some((name, axis @ ("x" | "y" | "z"), "m")) => {
                (name.to_string(), usize::from(axis.as_bytes()[0] - b'x'))
            }
            _ => {
                return Err(format!(
                    "column `{h}` is neither a plate force (fp<N>_fz_n), a marker coordinate in m (<NAME>_x_m) nor an acceleration in m/s2 (<NAME>_mps2)"
                ));
            }
        };
        marker_cols.entry(name).or_default()[k] = Some(c);
    }
    let mut times = Vec::new();
    let mut marker_times = Vec::new();
    let mut cells: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    let marker_columns: Vec<usize> = marker_cols.values().flatten().flatten().copied().collect();
    for (r, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("row {}: {e}", r + 2))?;
        let number = |c: usize| -> Result<Option<f64>, String> {
            let s = record.get(c).unwrap_or("");
            if s.is_empty() {
                return Ok(None);
            }
            s.parse::<f64>().map(Some).map_err(|_| {
                format!(
                    "row {}, column `{}`: `{s}` is not a number",
                    r + 2,
                    header[c]
                )
            })
        };
        let t = number(time)?.ok_or_else(|| format!("row {}: `time_s` is empty", r + 2))?;
        times.push(t);
        for &c in plate_cols
            .values()
            .flat_map(|cols| cols.iter().flatten())
            .chain(accel_cols.iter().map(|(_, c)| c))
        {
            let v = number(c)?
                .ok_or_else(|| format!("row {}, column `{}`: empty cell", r + 2, header[c]))?;
            cells[c].push(v);
        }
        let values: Vec<Option<f64>> = marker_columns
            .iter()
            .map(|&c| number(c))
            .collect::<Result<_, _>>()?;
        if values.iter().any(Option::is_some) {
            marker_times.push(t);
            for (&c, v) in marker_columns.iter().zip(values) {
                cells[c].push(v.unwrap_or(f64::NAN));
            }
        }
    }
    let rate = |t: &[f64], what: &str| -> Result<f64, String> {
        if t.len() < 2 {
            return Err(format!("it has fewer than two {what} rows"));
        }
        let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        let uneven = t
            .windows(2)
            .any(|w| ((w[1] - w[0]) - dt).abs() > 0.01 * dt.abs());
        if dt.is_nan() || dt <= 0.0 || uneven {
            return Err(format!("its {what} rows are not evenly spaced in time_s"));
        }
        // A rate within a millionth of a whole number of hertz is that number: the time
        // column's decimals do not round it to 999.9999999 Hz.
        let r = 1.0 / dt;
        Ok(if (r - r.round()).abs() < 1e-6 * r {
            r.round()
        } else {
            r
        })
    };
    let force_rate_hz = rate(&times, "force")?;
    let marker_rate_hz = if marker_cols.is_empty() {
        force_rate_hz
    } else {
        if marker_times.first() != times.first() {
            return Err(
                "its first row has no marker values: marker rows start with the first row".into(),
            );
        }
        rate(&marker_times, "marker")?
    };
    let last = plate_cols.keys().next_back().copied().unwrap_or(0);
    let plates = (1..=last)
        .map(|n| match plate_cols.get(&n) {
            Some([Some(z), Some(x)]) => Ok(PlateForce {
                vertical_n: std::mem::take(&mut cells[*z]),
                longitudinal_n: std::mem::take(&mut cells[*x]),
            }),
            _ => Err(format!(
                "plate {n} has no channels: columns fp{n}_fz_n and fp{n}_fx_n are both needed"
            )),
        })
        .collect();
    let markers = marker_cols
        .into_iter()
        .map(|(name, cols)| match cols {
            [Some(x), Some(y), Some(z)] => {
                let track = (0..cells[x].len())
                    .map(|i| [cells[x][i], cells[y][i], cells[z][i]])
                    .collect();
                Ok((name, track))
            }
            _ => {
                let axis = ["x", "y", "z"][cols.iter().position(Option::is_none).unwrap_or(0)];
                Err(format!(
                    "marker {name} has no {axis} column ({name}_{axis}_m)"
                ))
            }
        })
        .collect::<Result<_, _>>()?;
    let analog = accel_cols
        .into_iter()
        .map(|(name, c)| Channel {
            name,
            units: "m/s2".into(),
            samples: std::mem::take(&mut cells[c]),
        })
        .collect();
    Ok(Raw {
        force_rate_hz,
        plates,
        marker_rate_hz,
        markers,
        analog,
    })
}
