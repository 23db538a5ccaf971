//! SMD parameter laws against the published values (Tables 12, 13, 25, 28).

use stride::pedestrian::linear::{SmdBody, SmdLaw};

fn close(name: &str, ours: f64, published: f64, tol: f64) {
    assert!(
        (ours - published).abs() <= tol,
        "{name}: ours {ours}, published {published} ± {tol}"
    );
}

/// Table 28 and the Table 12 laws: Silva & Pimentel (2011) at (80 kg, 1.56 Hz), Aberfeldy TS-P2 →
/// m_p 60.55 kg, k_p 17 100 N/m (printed rounded; the laws give 17 098), c_p 1088 N s/m; at
/// (48 kg, 2.07 Hz), Złotnicka TS-P1 → 32.62 kg, 12 578 N/m, 630.11 N s/m (the laws give 630.0).
/// Tolerances: ±0.005 kg; k_p ±5 N/m (Aberfeldy, printed to 100) and ±1 N/m; c_p ±0.5 N s/m.
#[test]
fn silva_pimentel_table28() {
    let cases = [
        ((80.0, 1.56), (60.55, 17_100.0, 1088.0), 5.0),
        ((48.0, 2.07), (32.62, 12_578.0, 630.0), 1.0),
    ];
    for ((mass, fs), (m_p, k_p, c_p), k_tol) in cases {
        let b = SmdLaw::SilvaPimentel2011.body(mass, fs).unwrap();
        close(&format!("m_p at {mass} kg"), b.mass_kg, m_p, 0.005);
        close(
            &format!("k_p at {mass} kg"),
            b.stiffness_n_per_m,
            k_p,
            k_tol,
        );
        close(&format!("c_p at {mass} kg"), b.damping_n_s_per_m, c_p, 0.5);
    }
}

/// One Table 25 row: the law name and the published ranges of m_p, ξ_p (%), f_np.
struct Row {
    formulation: String,
    mp: Span,
    xi_pct: Span,
    fnp: Span,
}

fn table25() -> Vec<Row> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/thesis/table25_smd_aberfeldy.csv"
    );
    let mut reader = csv::Reader::from_path(path).expect("reference table 25");
    let headers = reader.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (f, mp0, mp1, xi0, xi1, fn0, fn1) = (
        col("formulation"),
        col("mp_min_kg"),
        col("mp_max_kg"),
        col("xi_p_min_pct"),
        col("xi_p_max_pct"),
        col("fnp_min_hz"),
        col("fnp_max_hz"),
    );
    reader
        .records()
        .map(|r| r.unwrap())
        .filter(|r| !r[mp0].is_empty())
        .map(|r| {
            let num = |i: usize| r[i].parse::<f64>().unwrap();
            Row {
                formulation: r[f].to_string(),
                mp: (num(mp0), num(mp1)),
                xi_pct: (num(xi0), num(xi1)),
                fnp: (num(fn0), num(fn1)),
            }
        })
        .collect()
}

/// (min, max) of a value.
type Span = (f64, f64);

/// (min, max) of a body figure over f_s = 1.53–1.57 Hz in 0.001 Hz steps.
fn range_over_fs(law: SmdLaw, figure: impl Fn(&SmdBody) -> f64) -> Span {
    (0..=40)
        .map(|k| figure(&law.body(80.0, 1.53 + 0.001 * f64::from(k)).unwrap()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// Table 25: the regression laws at M = 80 kg over the crossing's pacing rates
/// f_s = 1.53–1.57 Hz (data/thesis/README.md) span the printed m_p, ξ_p and f_np ranges.
/// Tolerance: each end within half a unit of the printed last digit (±0.005 kg, ±0.005 %,
/// ±0.005 Hz).
#[test]
fn regression_ranges_table25() {
    let rows = table25();
    let laws = [
        ("Silva & Pimentel (2011)", SmdLaw::SilvaPimentel2011),
        ("Silva et al. (2013)", SmdLaw::Silva2013),
        ("Toso et al. (2016)", SmdLaw::Toso2016),
    ];
    for (formulation, law) in laws {
        let row = rows
            .iter()
            .find(|r| r.formulation == formulation)
            .expect(formulation);
        let checks = [
            ("m_p", range_over_fs(law, |b| b.mass_kg), row.mp, 0.005),
            (
                "xi_p %",
                range_over_fs(law, |b| 100.0 * b.damping_ratio()),
                row.xi_pct,
                0.005,
            ),
            (
                "f_np",
                range_over_fs(law, |b| b.natural_frequency_hz()),
                row.fnp,
                0.005,
            ),
        ];
        for (name, ours, published, tol) in checks {
            eprintln!("{formulation} {name}: ours {ours:.4?}, Table 25 {published:?}");
            close(
                &format!("{formulation} {name} min"),
                ours.0,
                published.0,
                tol,
            );
            close(
                &format!("{formulation} {name} max"),
                ours.1,
                published.1,
                tol,
            );
        }
    }
}
