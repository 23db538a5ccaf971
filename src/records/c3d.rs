//! A reader of C3D files (the format of Qualisys and Vicon exports, c3d.org): the header,
//! the parameter section, 3D points and analog channels in integer or float form, Intel
//! (little-endian) or MIPS (big-endian) byte order, and the FORCE_PLATFORM group (types 1–4).
//!
//! Every bound is checked before it is read: a truncated or damaged file is an error saying
//! what is missing, never a panic.

use crate::gaitlab::PlateForce;
use std::collections::HashMap;

/// What stride reads from a C3D file, in SI units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct C3d {
    /// 3D frames per second, Hz.
    pub point_rate_hz: f64,
    /// Marker labels (POINT:LABELS), trimmed.
    pub point_labels: Vec<String>,
    /// Per label, per frame: x, y, z in m; NaN where the marker was not seen.
    pub points: Vec<Vec<[f64; 3]>>,
    /// Analog samples per second, Hz.
    pub analog_rate_hz: f64,
    /// Per analog channel: its samples, scaled to its units.
    pub analog: Vec<Vec<f64>>,
    /// Per analog channel: ANALOG:UNITS, trimmed.
    pub analog_units: Vec<String>,
    /// Per analog channel: ANALOG:LABELS, trimmed.
    pub analog_labels: Vec<String>,
    /// The force platforms, in FORCE_PLATFORM order.
    pub platforms: Vec<Platform>,
}

/// One force platform's description (FORCE_PLATFORM group).
#[derive(Clone, Debug, PartialEq)]
pub struct Platform {
    /// TYPE: 1, 2 (or 4) Fx Fy Fz first; 3 the eight Kistler channels.
    pub kind: i64,
    /// CORNERS in the lab frame, m: corner 1 lies in the plate's +x +y quadrant, then −x +y,
    /// −x −y, +x −y.
    pub corners: [[f64; 3]; 4],
    /// CHANNEL: the analog channels (1-based) of this plate, in its type's order.
    pub channels: Vec<usize>,
    /// CAL_MATRIX of a type 4 plate: row i gives force/moment i from its six channels
    /// (stored first index fastest, so element (i, j) is value i + 6 j).
    pub cal_matrix: Option<[[f64; 6]; 6]>,
}

/// A parameter's type, dimensions and bytes.
struct Param {
    kind: i8,
    dims: Vec<usize>,
    data: Vec<u8>,
}

/// Byte order of the numbers in the file.
#[derive(Clone, Copy)]
enum Order {
    Little,
    Big,
}

impl Order {
    fn u16(self, b: [u8; 2]) -> u16 {
        match self {
            Order::Little => u16::from_le_bytes(b),
            Order::Big => u16::from_be_bytes(b),
        }
    }

    fn i16(self, b: [u8; 2]) -> i16 {
        self.u16(b) as i16
    }

    fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Order::Little => f32::from_le_bytes(b),
            Order::Big => f32::from_be_bytes(b),
        }
    }
}

/// Bytes `at..at + N` of `bytes`, or what is missing.
fn take<const N: usize>(bytes: &[u8], at: usize, what: &str) -> Result<[u8; N], String> {
    at.checked_add(N)
        .and_then(|end| bytes.get(at..end))
        .and_then(|s| s.try_into().ok())
        .ok_or_else(|| {
            format!(
                "truncated: {what} needs bytes {at}..{} but the file has {} bytes",
                at.saturating_add(N),
                bytes.len()
            )
        })
}

struct Params {
    order: Order,
    map: HashMap<(String, String), Param>,
}

impl Params {
    fn get(&self, group: &str, name: &str) -> Option<&Param> {
        self.map.get(&(group.to_string(), name.to_string()))
    }

    /// Numbers of an integer, byte or float parameter, as f64.
    fn numbers(&self, group: &str, name: &str) -> Option<Vec<f64>> {
        let p = self.get(group, name)?;
        let o = self.order;
        Some(match p.kind {
            1 => p.data.iter().map(|&b| f64::from(b)).collect(),
            2 => p
                .data
                .chunks_exact(2)
                .map(|c| f64::from(o.i16([c[0], c[1]])))
                .collect(),
            4 => p
                .data
                .chunks_exact(4)
                .map(|c| f64::from(o.f32([c[0], c[1], c[2], c[3]])))
                .collect(),
            _ => return None,
        })
    }

    fn number(&self, group: &str, name: &str) -> Option<f64> {
        self.numbers(group, name)?.first().copied()
    }

    /// The strings of a character parameter (first dimension: the length of each).
    fn strings(&self, group: &str, name: &str) -> Option<Vec<String>> {
        let p = self.get(group, name)?;
        if p.kind != -1 {
            return None;
        }
        let len = p.dims.first().copied().unwrap_or(p.data.len()).max(1);
        Some(
            p.data
                .chunks(len)
                .map(|c| String::from_utf8_lossy(c).trim().to_string())
                .collect(),
        )
    }
}

/// Parse the parameter section starting at byte `start`.
fn parameters(bytes: &[u8], start: usize) -> Result<Params, String> {
    let head: [u8; 4] = take(bytes, start, "the parameter section's header")?;
    let order = match head[3] {
        84 => Order::Little,
        86 => Order::Big,
        85 => {
            return Err(
                "its numbers are in DEC (VAX) form, which stride does not read: export the file with the Intel processor type"
                    .into(),
            );
        }
        other => {
            return Err(format!(
                "unknown processor type {other} in the parameter section (84 Intel, 85 DEC, 86 MIPS)"
            ));
        }
    };
    let end = start + 512 * usize::from(head[2]).max(1);
    let mut groups: HashMap<i8, String> = HashMap::new();
    let mut raw: Vec<(i8, String, Param)> = Vec::new();
    let mut pos = start + 4;
    while pos + 2 <= end.min(bytes.len()) {
        let [nlen, gid]: [u8; 2] = take(bytes, pos, "a parameter entry")?;
        let nlen = usize::from((nlen as i8).unsigned_abs());
        if nlen == 0 {
            break;
        }
        let gid = gid as i8;
        let name_at = pos + 2;
        let name = bytes
            .get(name_at..name_at + nlen)
            .ok_or_else(|| format!("truncated: a parameter name at byte {name_at}"))?;
        let name = String::from_utf8_lossy(name).trim().to_uppercase();
        let off_at = name_at + nlen;
        let next = order.i16(take(bytes, off_at, "a parameter's link to the next")?);
        if gid > 0 {
            let [kind, ndim]: [u8; 2] = take(bytes, off_at + 2, "a parameter's type")?;
            let dims_at = off_at + 4;
            let dims: Vec<usize> = bytes
                .get(dims_at..dims_at + usize::from(ndim))
                .ok_or_else(|| format!("truncated: the dimensions of parameter {name}"))?
                .iter()
                .map(|&d| usize::from(d))
                .collect();
            let kind = kind as i8;
            let size = usize::from(kind.unsigned_abs()) * dims.iter().product::<usize>();
            let data_at = dims_at + dims.len();
            let data = bytes
                .get(data_at..data_at + size)
                .ok_or_else(|| format!("truncated: the data of parameter {name}"))?
                .to_vec();
            raw.push((gid, name, Param { kind, dims, data }));
        } else if gid < 0 {
            groups.insert(-gid, name);
        }
        if next <= 0 {
            break;
        }
        pos = off_at + next as usize;
    }
    let map = raw
        .into_iter()
        .filter_map(|(gid, name, p)| groups.get(&gid).map(|g| ((g.clone(), name), p)))
        .collect();
    Ok(Params { order, map })
}

/// Point units per metre (a divisor: mm / 1000 rounds as a CSV export in m does).
fn point_units_per_m(units: &str) -> Result<f64, String> {
    match units.to_lowercase().as_str() {
        "mm" => Ok(1e3),
        "cm" => Ok(1e2),
        "m" => Ok(1.0),
        other => Err(format!(
            "unknown point units '{other}' (POINT:UNITS): stride reads mm, cm or m"
        )),
    }
}

/// Read a C3D file's bytes.
pub fn parse(bytes: &[u8]) -> Result<C3d, String> {
    let header: [u8; 512] = take(bytes, 0, "the header")?;
    if header[1] != 0x50 {
        return Err("not a C3D file (its second byte is not 0x50)".into());
    }
    let param_block = usize::from(header[0]);
    if param_block == 0 {
        return Err("the header points to parameter block 0".into());
    }
    let params = parameters(bytes, (param_block - 1) * 512)?;
    let o = params.order;
    let word = |i: usize| o.u16([header[2 * i], header[2 * i + 1]]);
    let points_n = params
        .number("POINT", "USED")
        .map_or(usize::from(word(1)), |v| v.max(0.0) as usize);
    let analog_per_frame = usize::from(word(2));
    let first = usize::from(word(3));
    let last = usize::from(word(4));
    let mut frames = (last + 1).saturating_sub(first.max(1));
    if let Some(f) = params.number("POINT", "FRAMES") {
        let f = if f < 0.0 { f + 65536.0 } else { f } as usize;
        frames = frames.max(f);
    }
    let scale = f64::from(o.f32([header[12], header[13], header[14], header[15]]));
    let data_block = params
        .number("POINT", "DATA_START")
        .map_or(usize::from(word(8)), |v| {
            (if v < 0.0 { v + 65536.0 } else { v }) as usize
        });
    let rate = f64::from(o.f32([header[20], header[21], header[22], header[23]]));
    if data_block == 0 {
        return Err("the header points to data block 0".into());
    }
    let float = scale < 0.0;
    let width = if float { 4 } else { 2 };
    let frame_bytes = (4 * points_n + analog_per_frame) * width;
    let start = (data_block - 1) * 512;
    let need = frames
        .checked_mul(frame_bytes)
        .and_then(|b| b.checked_add(start))
        .ok_or("the frame count and size overflow")?;
    if bytes.len() < need {
        return Err(format!(
            "truncated: {frames} frames of {frame_bytes} bytes from byte {start} need {need} bytes, the file has {}",
            bytes.len()
        ));
    }
    let value = |at: usize| -> f64 {
        if float {
            f64::from(o.f32([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]))
        } else {
            f64::from(o.i16([bytes[at], bytes[at + 1]]))
        }
    };
    let labels = params.strings("POINT", "LABELS").unwrap_or_default();
    let per_m = if points_n > 0 {
        let units = params
            .strings("POINT", "UNITS")
            .and_then(|u| u.into_iter().next())
            .ok_or("POINT:UNITS is missing: the marker units are unknown")?;
        point_units_per_m(&units)?
    } else {
        1.0
    };
    let point_factor = if float { 1.0 } else { scale.abs() };
    let mut points = vec![Vec::with_capacity(frames); points_n];
    let analog_n = params
        .number("ANALOG", "USED")
        .map_or(0, |v| v.max(0.0) as usize);
    let per_channel = analog_per_frame.checked_div(analog_n).unwrap_or(0);
    let mut analog = vec![Vec::with_capacity(frames * per_channel); analog_n];
    for f in 0..frames {
        let base = start + f * frame_bytes;
        for (p, track) in points.iter_mut().enumerate() {
            let at = base + 4 * p * width;
            let residual = value(at + 3 * width);
            track.push(if residual < 0.0 {
                [f64::NAN; 3]
            } else {
                std::array::from_fn(|k| value(at + k * width) * point_factor / per_m)
            });
        }
        let abase = base + 4 * points_n * width;
        for s in 0..per_channel {
            for (c, channel) in analog.iter_mut().enumerate() {
                channel.push(value(abase + (s * analog_n + c) * width));
            }
        }
    }
    let unsigned = params
        .strings("ANALOG", "FORMAT")
        .and_then(|f| f.into_iter().next())
        .is_some_and(|f| f.eq_ignore_ascii_case("UNSIGNED"));
    let gen_scale = params.number("ANALOG", "GEN_SCALE").unwrap_or(1.0);
    let scales = params.numbers("ANALOG", "SCALE").unwrap_or_default();
    let offsets = params.numbers("ANALOG", "OFFSET").unwrap_or_default();
    for (c, channel) in analog.iter_mut().enumerate() {
        let s = scales.get(c).copied().unwrap_or(1.0) * gen_scale;
        let off = offsets.get(c).copied().unwrap_or(0.0);
        for v in channel.iter_mut() {
            let raw = if unsigned && !float && *v < 0.0 {
                *v + 65536.0
            } else {
                *v
            };
            *v = (raw - off) * s;
        }
    }
    let analog_rate = params
        .number("ANALOG", "RATE")
        .unwrap_or(rate * per_channel as f64);
    let mut analog_units = params.strings("ANALOG", "UNITS").unwrap_or_default();
    analog_units.resize(analog_n, String::new());
    let mut analog_labels = params.strings("ANALOG", "LABELS").unwrap_or_default();
    analog_labels.resize(analog_n, String::new());
    Ok(C3d {
        point_rate_hz: rate,
        point_labels: (0..points_n)
            .map(|i| labels.get(i).cloned().unwrap_or_default())
            .collect(),
        points,
        analog_rate_hz: analog_rate,
        analog,
        analog_units,
        analog_labels,
        platforms: platforms(&params, per_m)?,
    })
}

/// The FORCE_PLATFORM group; corners are in the POINT units.
fn platforms(params: &Params, per_m: f64) -> Result<Vec<Platform>, String> {
    let used = params
        .number("FORCE_PLATFORM", "USED")
        .map_or(0, |v| v.max(0.0) as usize);
    if used == 0 {
        return Ok(Vec::new());
    }
    let need = |name: &str| {
        params
            .numbers("FORCE_PLATFORM", name)
            .ok_or_else(|| format!("FORCE_PLATFORM:{name} is missing ({used} plates used)"))
    };
    let kinds = need("TYPE")?;
    let corners = need("CORNERS")?;
    let cal = params
        .numbers("FORCE_PLATFORM", "CAL_MATRIX")
        .unwrap_or_default();
    let channels = params
        .numbers("FORCE_PLATFORM", "CHANNEL")
        .unwrap_or_default();
    let per_plate = params
        .get("FORCE_PLATFORM", "CHANNEL")
        .and_then(|p| p.dims.first().copied())
        .unwrap_or(0);
    (0..used)
        .map(|i| {
            let kind = *kinds
                .get(i)
                .ok_or_else(|| format!("FORCE_PLATFORM:TYPE has no entry for plate {}", i + 1))?
                as i64;
            let c = corners.get(12 * i..12 * i + 12).ok_or_else(|| {
                format!("FORCE_PLATFORM:CORNERS has no corners for plate {}", i + 1)
            })?;
            let chans: Vec<usize> = channels
                .get(per_plate * i..per_plate * (i + 1))
                .unwrap_or(&[])
                .iter()
                .map(|&c| c.max(0.0) as usize)
                .collect();
            let cal_matrix = cal
                .get(36 * i..36 * i + 36)
                .map(|m| std::array::from_fn(|row| std::array::from_fn(|col| m[row + 6 * col])));
            Ok(Platform {
                kind,
                corners: std::array::from_fn(|k| std::array::from_fn(|j| c[3 * k + j] / per_m)),
                channels: chans,
                cal_matrix,
            })
        })
        .collect()
}

impl C3d {
    /// The ground reaction force on the foot of plate `i` (0-based) in the lab frame: the
    /// force on the plate from its channels (Fx, Fy, Fz in plate axes; type 3 from its eight
    /// channels; type 4 its calibration matrix times its six channels), turned into the lab
    /// frame by the plate axes of its corners, reversed.
    pub fn plate_force(&self, i: usize) -> Result<PlateForce, String> {
        let plate = &self.platforms[i];
        let n = i + 1;
        let needed = match plate.kind {
            1 | 2 => 3,
            3 => 8,
            4 => 6,
            k => return Err(format!("plate {n} is of unknown type {k}")),
        };
        let cal = match (plate.kind, plate.cal_matrix) {
            (4, None) => {
                return Err(format!(
                    "plate {n} is of type 4 but FORCE_PLATFORM:CAL_MATRIX holds no 6 × 6 matrix for it"
                ));
            }
            (4, m) => m,
            _ => None,
        };
        if plate.channels.len() < needed || plate.channels[..needed].contains(&0) {
            return Err(format!(
                "plate {n} has no force channels: FORCE_PLATFORM:CHANNEL gives {:?}, type {} needs {needed}",
                plate.channels, plate.kind
            ));
        }
        let mut chans = Vec::with_capacity(needed);
        for &c in &plate.channels[..needed] {
            let samples = self.analog.get(c - 1).ok_or_else(|| {
                format!(
                    "plate {n}'s channel {c} is not in the record ({} analog channels)",
                    self.analog.len()
                )
            })?;
            let units = self.analog_units.get(c - 1).map_or("", String::as_str);
            // A type 4 plate's channels are raw (often V): its matrix gives newtons.
            if units != "N" && cal.is_none() {
                return Err(format!(
                    "unknown units '{units}' of analog channel {c} (plate {n}): stride reads forces in N"
                ));
            }
            chans.push(samples);
        }
        let len = chans.iter().map(|c| c.len()).min().unwrap_or(0);
        let component = |k: usize, j: usize| -> f64 {
            if let Some(m) = &cal {
                return (0..6).map(|c| m[k][c] * chans[c][j]).sum();
            }
            match (plate.kind, k) {
                (3, 0) => chans[0][j] + chans[1][j],
                (3, 1) => chans[2][j] + chans[3][j],
                (3, _) => chans[4][j] + chans[5][j] + chans[6][j] + chans[7][j],
                (_, k) => chans[k][j],
            }
        };
        let axes = plate_axes(&plate.corners)
            .ok_or_else(|| format!("plate {n}'s corners do not span a rectangle"))?;
        let mut out = PlateForce {
            vertical_n: Vec::with_capacity(len),
            longitudinal_n: Vec::with_capacity(len),
        };
        for j in 0..len {
            let f: [f64; 3] = std::array::from_fn(|k| component(k, j));
            let lab: [f64; 3] =
                std::array::from_fn(|d| axes[0][d] * f[0] + axes[1][d] * f[1] + axes[2][d] * f[2]);
            out.vertical_n.push(-lab[2]);
            out.longitudinal_n.push(-lab[0]);
        }
        Ok(out)
    }
}

/// The plate's x, y, z axes in the lab frame from its corners (x: corner 2 → 1, y: corner
/// 4 → 1, z = x × y).
fn plate_axes(c: &[[f64; 3]; 4]) -> Option<[[f64; 3]; 3]> {
    let unit = |a: [f64; 3], b: [f64; 3]| {
        let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        (n > 0.0).then(|| d.map(|v| v / n))
    };
    let x = unit(c[0], c[1])?;
    let y = unit(c[0], c[3])?;
    let z = [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ];
    Some([x, y, z])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numbers of a hand-built file in either byte order.
    struct Writer {
        big: bool,
        bytes: Vec<u8>,
    }

    impl Writer {
        fn u8(&mut self, v: u8) {
            self.bytes.push(v);
        }
        /// Append a value given in both byte orders, in the file's.
        fn ordered<const N: usize>(&mut self, (le, be): ([u8; N], [u8; N])) {
            self.bytes
                .extend_from_slice(if self.big { &be } else { &le });
        }
        fn i16(&mut self, v: i16) {
            self.ordered((v.to_le_bytes(), v.to_be_bytes()));
        }
        fn f32(&mut self, v: f32) {
            self.ordered((v.to_le_bytes(), v.to_be_bytes()));
        }
        /// The bytes `put` writes, in this file's byte order (a parameter's data).
        fn encoded(&self, put: impl FnOnce(&mut Writer)) -> Vec<u8> {
            let mut scratch = Writer {
                big: self.big,
                bytes: Vec::new(),
            };
            put(&mut scratch);
            scratch.bytes
        }
        fn pad_to(&mut self, len: usize) {
            self.bytes.resize(len, 0);
        }
        /// A group entry (id) or a parameter entry of group `gid` with `kind`, `dims`, `data`.
        fn entry(&mut self, name: &str, gid: i8, param: Option<(i8, &[u8], Vec<u8>)>, last: bool) {
            self.u8(name.len() as u8);
            self.u8(gid as u8);
            self.bytes.extend_from_slice(name.as_bytes());
            let size = param
                .as_ref()
                .map_or(0, |(_, d, data)| 2 + d.len() + data.len());
            self.i16(if last { 0 } else { (2 + size + 1) as i16 });
            if let Some((kind, dims, data)) = param {
                self.u8(kind as u8);
                self.u8(dims.len() as u8);
                self.bytes.extend_from_slice(dims);
                self.bytes.extend_from_slice(&data);
            }
            self.u8(0);
        }
    }

    /// One marker LHEE at (1000 + f, 200, 50) mm in frames f = 0, 1, one type 3 plate whose
    /// vertical channels hold 100 N each and whose two x channels hold 10 N each, axes
    /// x = lab x, y = −lab y, z down.
    fn file(big: bool, float: bool, point_units: &str, force_units: u8, processor: u8) -> Vec<u8> {
        let mut w = Writer {
            big,
            bytes: Vec::new(),
        };
        let scale = if float { -1.0 } else { 0.1 };
        w.u8(2);
        w.u8(0x50);
        for v in [1, 8, 1, 2, 0] {
            w.i16(v);
        }
        w.f32(scale);
        w.i16(4);
        w.i16(1);
        w.f32(100.0);
        w.pad_to(512);
        w.u8(1);
        w.u8(0x50);
        w.u8(2);
        w.u8(processor);
        let num = |w: &Writer, v: &[i16]| w.encoded(|s| v.iter().for_each(|x| s.i16(*x)));
        let floats = |w: &Writer, v: &[f32]| w.encoded(|s| v.iter().for_each(|x| s.f32(*x)));
        w.entry("POINT", -1, None, false);
        let used = num(&w, &[1]);
        w.entry("USED", 1, Some((2, &[], used)), false);
        let units = point_units.as_bytes().to_vec();
        w.entry("UNITS", 1, Some((-1, &[units.len() as u8], units)), false);
        w.entry("LABELS", 1, Some((-1, &[4, 1], b"LHEE".to_vec())), false);
        w.entry("ANALOG", -2, None, false);
        let used = num(&w, &[8]);
        w.entry("USED", 2, Some((2, &[], used)), false);
        w.entry("UNITS", 2, Some((-1, &[1, 8], vec![force_units; 8])), false);
        w.entry("FORCE_PLATFORM", -3, None, false);
        let used = num(&w, &[1]);
        w.entry("USED", 3, Some((2, &[], used)), false);
        let kind = num(&w, &[3]);
        w.entry("TYPE", 3, Some((2, &[1], kind)), false);
        let c: Vec<f32> = [
            [2000.0, -200.0],
            [0.0, -200.0],
            [0.0, 200.0],
            [2000.0, 200.0],
        ]
        .iter()
        .flat_map(|[x, y]| [*x, *y, 0.0])
        .collect();
        let corners = floats(&w, &c);
        w.entry("CORNERS", 3, Some((4, &[3, 4, 1], corners)), false);
        let channels = num(&w, &[1, 2, 3, 4, 5, 6, 7, 8]);
        w.entry("CHANNEL", 3, Some((2, &[8, 1], channels)), true);
        w.pad_to(3 * 512);
        for f in 0..2 {
            let point = [1000.0 + f as f32, 200.0, 50.0, 0.0];
            let analog = [10.0, 10.0, 0.0, 0.0, 100.0, 100.0, 100.0, 100.0];
            for v in point
                .iter()
                .map(|p| if float { *p } else { p / 0.1 })
                .chain(analog)
            {
                if float {
                    w.f32(v)
                } else {
                    w.i16(v.round() as i16)
                }
            }
        }
        w.bytes
    }

    #[test]
    fn integer_intel_and_float_mips_files_read_alike() {
        for (big, float) in [(false, false), (true, true), (true, false), (false, true)] {
            let c = parse(&file(big, float, "mm", b'N', if big { 86 } else { 84 })).unwrap();
            assert_eq!(c.point_labels, ["LHEE"]);
            assert_eq!((c.point_rate_hz, c.analog_rate_hz), (100.0, 100.0));
            for (f, p) in c.points[0].iter().enumerate() {
                let want = [(1000.0 + f as f64) / 1000.0, 0.2, 0.05];
                assert!(
                    p.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6),
                    "{big} {float}: {p:?}"
                );
            }
            let force = c.plate_force(0).unwrap();
            assert_eq!(force.vertical_n, [400.0, 400.0], "{big} {float}");
            assert_eq!(force.longitudinal_n, [-20.0, -20.0], "{big} {float}");
        }
    }

    #[test]
    fn bad_files_are_refused_in_words() {
        let err = |b: Vec<u8>| {
            parse(&b)
                .and_then(|c| c.plate_force(0).map(|_| ()))
                .unwrap_err()
        };
        assert!(err(file(false, true, "in", b'N', 84)).contains("unknown point units 'in'"));
        assert!(err(file(false, true, "mm", b'K', 84)).contains("unknown units 'K'"));
        assert!(err(file(false, true, "mm", b'N', 85)).contains("DEC"));
        assert!(err(vec![0; 600]).contains("not a C3D file"));
        let good = file(false, false, "mm", b'N', 84);
        for len in 0..good.len() {
            assert!(parse(&good[..len]).is_err(), "{len} bytes");
        }
    }
}
