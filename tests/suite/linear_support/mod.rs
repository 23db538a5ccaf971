//! The thesis' footbridges and pedestrian groups, shared by `tests/suite/linear_crossings.rs` and
//! `benches/crossing.rs` (docs/models.md "Structures").

use stride::pedestrian::linear::{Body, Harmonic, LinearPedestrian, Pacing, SmdLaw};
use stride::structure::{Direction, Mode, ModeShape, ResponsePoint, ShapeExpr, Structure};

/// Aberfeldy, Table 18: 2547 kg, ζ 0.84 %, f_n 1.59 Hz, 63 m main span, Eq. 44, mid-span 31.5 m.
pub fn aberfeldy() -> Structure {
    let eq44 = ShapeExpr::parse("0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)")
        .expect("Eq. 44 parses");
    Structure {
        length_m: 63.0,
        modes: vec![Mode {
            mass_kg: 2547.0,
            frequency_hz: 1.59,
            damping_ratio: 0.0084,
            shape: ModeShape::Expr(eq44),
        }],
        points: vec![ResponsePoint {
            name: "midspan".into(),
            x_m: 31.5,
        }],
    }
}

/// Złotnicka, Tables 19/28 and docs/models.md: 22 205.8 kg, f_n 2.07 Hz, ζ 2.5 %, 68 m, Eq. 45 on
/// 0–34 m mirrored antisymmetrically, response 16 m from the edge.
pub fn zlotnicka() -> Structure {
    let eq45 = vec![
        2.96e-3, 1.32e-1, 3.79e-3, -1.24e-3, 6.41e-5, -1.48e-6, 1.60e-8, -6.54e-11, -1.37e-14,
    ];
    Structure {
        length_m: 68.0,
        modes: vec![Mode {
            mass_kg: 22_205.8,
            frequency_hz: 2.07,
            damping_ratio: 0.025,
            shape: ModeShape::Mirror {
                about_m: 34.0,
                shape: Box::new(ModeShape::Polynomial(eq45)),
            },
        }],
        points: vec![ResponsePoint {
            name: "p16".into(),
            x_m: 16.0,
        }],
    }
}

/// A group of `count` entering at 0 with constant f_s and one harmonic, MF or with the Silva &
/// Pimentel (2011) body at (mass, f_s).
pub fn group(
    mass_kg: f64,
    count: u32,
    fs_hz: f64,
    speed_mps: f64,
    dlf: f64,
    smd: bool,
) -> LinearPedestrian {
    let body = if smd {
        Body::Smd(
            SmdLaw::SilvaPimentel2011
                .body(mass_kg, fs_hz)
                .expect("Table 12 law"),
        )
    } else {
        Body::Force
    };
    LinearPedestrian {
        mass_kg,
        count,
        enter_at_s: 0.0,
        x0_m: 0.0,
        direction: Direction::Forward,
        speed_mps,
        pacing: Pacing::Constant { fs_hz },
        harmonics: Harmonic::with_default_phases(&[dlf]),
        body,
    }
}
