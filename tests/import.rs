//! The measurement importer against one fixture per export dialect, the measured records in
//! `data/realdata/`, three raw originals as their authors saved them, and the error cases.
//! Fixtures: `tests/fixtures/import/` (the raw originals in `raw/`, provenance in `raw/SOURCES.md`).

use std::path::PathBuf;

use pendulum::data::{AngleUnit, ImportError, ImportOptions, Measurement, TimeUnit, import_csv};

fn path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn fixture(name: &str) -> Vec<u8> {
    let p = path(&format!("tests/fixtures/import/{name}"));
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn import_with(name: &str, opts: &ImportOptions) -> Measurement {
    import_csv(&fixture(name), opts).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn import(name: &str) -> Measurement {
    import_with(name, &ImportOptions::default())
}

fn error_with(name: &str, opts: &ImportOptions) -> (ImportError, String) {
    match import_csv(&fixture(name), opts) {
        Ok(m) => panic!("{name}: expected an error, got {}", m.report.summary()),
        Err(e) => {
            let msg = e.to_string();
            (e, msg)
        }
    }
}

fn error(name: &str) -> (ImportError, String) {
    error_with(name, &ImportOptions::default())
}

#[track_caller]
fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} != {b}");
}

#[track_caller]
fn ends(m: &Measurement, n: usize, t: (f64, f64), phi: (f64, f64)) {
    assert_eq!(m.t_s.len(), n, "{}", m.report.summary());
    assert_eq!(m.phi_rad.len(), n);
    close(m.t_s[0], t.0);
    close(m.t_s[n - 1], t.1);
    close(m.phi_rad[0], phi.0);
    close(m.phi_rad[n - 1], phi.1);
    assert!(m.t_s.windows(2).all(|w| w[1] > w[0]), "time not strictly increasing");
    assert_eq!(m.report.rows_read - m.report.rows_skipped, n);
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

// ---------------------------------------------------------------- measured records

#[test]
fn real_opencv_string_pendulum() {
    let bytes = std::fs::read(path("data/realdata/opencv_simple_L065.csv")).unwrap();
    let m = import_csv(&bytes, &ImportOptions::default()).unwrap();
    ends(&m, 2330, (0.0, 116.40911111111112), (0.7020338666008175, -0.12161902326134658));
    close(m.t_s[1], 0.04996666666666716);
    close(m.phi_rad[1], 0.6723684674340222);
    let r = &m.report;
    assert_eq!((r.rows_read, r.rows_skipped), (2330, 0));
    assert_eq!(r.columns, ["t_s", "angle_rad", "fit_residual_rad"]);
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str(), r.time_unit.as_str()), ("t_s", "angle_rad", "s"));
    assert_eq!(r.angle_unit, AngleUnit::Rad);
    assert!(r.candidates.is_empty(), "the fit residual is not an angle candidate: {:?}", r.candidates);
    assert_eq!(r.summary(), "2,330 rows, time from 't_s', angle from 'angle_rad' in radians, no rows skipped");
}

#[test]
fn real_rotary_encoder() {
    let bytes = std::fs::read(path("data/realdata/rotary_arm_encoder_1kHz_90deg.csv")).unwrap();
    let m = import_csv(&bytes, &ImportOptions::default()).unwrap();
    ends(&m, 5000, (0.0, 4.999), (deg(-90.36), deg(24.82)));
    assert!((m.phi_rad[0] - (-90.36f64).to_radians()).abs() < 1e-12);
    assert!((m.phi_rad[0] - -90.36 * std::f64::consts::PI / 180.0).abs() < 1e-12);
    close(m.t_s[1], 0.001);
    close(m.phi_rad[1], deg(-90.64));
    let r = &m.report;
    assert_eq!((r.rows_read, r.rows_skipped), (5000, 0));
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str()), ("t_s_nominal", "angle_deg_reported"));
    assert_eq!(r.angle_unit, AngleUnit::Deg);
    assert_eq!(r.summary(), "5,000 rows, time from 't_s_nominal', angle from 'angle_deg_reported' in degrees, no rows skipped");
}

#[test]
fn real_records_keep_their_attribution() {
    let s = std::fs::read_to_string(path("data/realdata/SOURCES.md")).unwrap();
    assert!(s.contains("MIT, (c) 2021 Tyler Tian") && s.contains("MIT, (c) 2025 jensen-benard"));
}

// ---------------------------------------------------------------- phyphox

#[test]
fn phyphox_gyroscope_is_angular_velocity() {
    let m = import("phyphox_gyroscope_comma.csv");
    assert!(m.phi_rad.is_empty(), "no angle is invented");
    assert_eq!(m.omega_rad_s, [-3.401e-1, -3.301e-1, -3.201e-1], "the y axis varies most");
    assert_eq!(m.report.omega_column.as_deref(), Some("Gyroscope y (rad/s)"));
    // Only a magnitude: no signed axis to use.
    let e = import_csv(b"\"Time (s)\",\"Absolute (rad/s)\"\n0,0.1\n0.01,0.2\n", &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, ImportError::AngularVelocityOnly { ref columns } if columns.len() == 1), "{e:?}");
    assert!(e.to_string().contains("only as a magnitude") && e.to_string().contains("'Absolute (rad/s)'"), "{e}");
}

#[test]
fn phyphox_gyroscope_swinging_phone_gives_omega_only() {
    let m = import("phyphox_gyroscope_swing.csv");
    assert_eq!(m.t_s.len(), 500);
    assert!(m.phi_rad.is_empty());
    assert_eq!(m.omega_rad_s.len(), 500);
    let r = &m.report;
    assert_eq!(r.omega_column.as_deref(), Some("Gyroscope z (rad/s)"), "z is the swing axis");
    assert_eq!(r.angle_column, "");
    assert_eq!(r.summary(), "500 rows, time from 'Time (s)', angular velocity from 'Gyroscope z (rad/s)' in rad/s (no angle), no rows skipped");
    let note = r.notes.iter().find(|n| n.starts_with("angular velocity only")).expect("a note on the axis");
    assert!(note.contains("the axis that oscillates most") && note.contains("'Absolute (rad/s)' not considered"), "{note}");
    // The values are the z column's, in rad/s (first row 0.0123 s: −0.61·0.0483·… from the fixture).
    let max = m.omega_rad_s.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!((2.0..3.0).contains(&max), "peak |ω| = {max} rad/s");
    // Another axis when asked.
    let m = import_with("phyphox_gyroscope_swing.csv", &ImportOptions { angle_column: Some(1), ..Default::default() });
    assert_eq!(m.phi_rad.len(), 500, "a chosen column is read as an angle, with a note");
    assert!(m.report.notes.iter().any(|n| n.contains("does not look like a measured angle")));
}

#[test]
fn phyphox_comma_scientific_nan() {
    let m = import("phyphox_comma.csv");
    ends(&m, 4, (0.0, 0.04), (deg(12.5), deg(11.9)));
    let r = &m.report;
    assert_eq!(r.dialect, "comma-delimited, decimal point, 1 header line");
    assert_eq!(r.columns, ["Time (s)", "Tilt up/down (deg)", "Tilt left/right (deg)"]);
    assert_eq!(r.column_units, ["s", "deg", "deg"]);
    assert_eq!(r.candidates, [1, 2], "two tilt angles: first taken, both listed");
    assert_eq!(r.angle_column, "Tilt up/down (deg)");
    assert_eq!(r.skipped, [(4, "NaN in column 'Tilt up/down (deg)'".to_string())]);
    assert_eq!(r.summary(), "5 rows, time from 'Time (s)', angle from 'Tilt up/down (deg)' in degrees, 1 row skipped (1 NaN)");
    assert!(r.notes.iter().any(|n| n.starts_with("uneven time steps: median 0.01 s, largest 0.02 s")), "{:?}", r.notes);
}

#[test]
fn phyphox_tab_translated_names() {
    let m = import("phyphox_tab.csv");
    ends(&m, 4, (0.1751839330, 0.3251839330), (deg(-5.0), deg(-1.0)));
    let r = &m.report;
    assert_eq!(r.dialect, "tab-delimited, decimal point, 1 header line");
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str()), ("Zeit (s)", "Neigung vor/zurück (°)"));
    assert!(r.notes.iter().any(|n| n == "time starts at 0.175183933 s; kept as recorded (not shifted to zero)"), "{:?}", r.notes);
}

#[test]
fn phyphox_semicolon_empty_cells() {
    let m = import("phyphox_semicolon.csv");
    ends(&m, 3, (0.0, 0.15), (deg(20.0), deg(10.0)));
    let r = &m.report;
    assert_eq!(r.dialect, "semicolon-delimited, decimal point, 1 header line");
    // Row 3 lacks only the unused second tilt; row 4 lacks the angle.
    assert_eq!((r.rows_read, r.rows_skipped), (4, 1));
    assert_eq!(r.skipped, [(4, "empty cell in column 'Tilt up/down (deg)'".to_string())]);
    close(m.t_s[1], 0.05);
    close(m.phi_rad[1], deg(18.0));
}

#[test]
fn phyphox_tab_decimal_comma() {
    let m = import("phyphox_tab_decimal_comma.csv");
    ends(&m, 3, (0.0, 0.02), (deg(12.5), deg(12.2)));
    assert_eq!(m.report.dialect, "tab-delimited, decimal comma, 1 header line");
}

#[test]
fn phyphox_semicolon_decimal_comma() {
    let m = import("phyphox_semicolon_decimal_comma.csv");
    ends(&m, 3, (0.1751839330, 0.2051839330), (deg(-2.5), deg(-2.2)));
    let r = &m.report;
    assert_eq!(r.dialect, "semicolon-delimited, decimal comma, 1 header line");
    assert_eq!((r.rows_read, r.rows_skipped), (4, 1));
    assert_eq!(r.skipped[0].0, 4);
}

// ---------------------------------------------------------------- Tracker

#[test]
fn tracker6_multi_track_theta_in_degrees() {
    let m = import("tracker6_multi.txt");
    ends(&m, 4, (0.0, 0.133), (deg(20.1), deg(15.2)));
    let r = &m.report;
    assert_eq!(r.dialect, "tab-delimited, decimal point, 3 header lines");
    assert_eq!(r.columns, ["t", "θ", "ω", "t", "x", "y"], "trailing tab dropped");
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str(), r.angle_unit), ("t", "θ", AngleUnit::Deg));
    assert!(r.candidates.is_empty(), "ω is not a candidate");
    assert!(r.notes.iter().any(|n| n.contains("read as degrees (Tracker's default)")));
    assert!(r.notes.iter().any(|n| n == "2 lines above the column names skipped, first: line 1 '#multi:'"), "{:?}", r.notes);
    assert!(r.notes.iter().any(|n| n == "no time unit for 't'; seconds assumed"));
}

#[test]
fn tracker5_track_name_line_tex_names() {
    let m = import("tracker5_tab.txt");
    ends(&m, 3, (0.0, 0.08), (deg(2.86), deg(1.34)));
    let r = &m.report;
    assert_eq!(r.columns, ["t", "x", "y", "v_{x}", "θ"]);
    assert_eq!(r.dialect, "tab-delimited, decimal point, 2 header lines");
    assert!(r.notes.iter().any(|n| n.contains("line 1 'cm_A'")));
}

#[test]
fn tracker_space_delimited_decimal_comma() {
    let m = import("tracker_space_decimal_comma.txt");
    ends(&m, 3, (0.0, 0.08), (deg(2.86), deg(1.34)));
    assert_eq!(m.report.dialect, "whitespace-delimited, decimal comma, 2 header lines");
    assert_eq!(m.report.columns, ["t", "x", "y", "θ"]);
}

#[test]
fn tracker_comma_delimited_decimal_comma_is_repaired() {
    let opts = ImportOptions { pivot_xy: Some((0.0, 0.0)), ..Default::default() };
    let m = import_with("tracker_comma_decimal_comma.txt", &opts);
    ends(&m, 9, (0.0, 0.3), (0.799f64.atan2(1.897), 1.001f64.atan2(1.806)));
    let r = &m.report;
    assert_eq!(r.dialect, "comma-delimited, decimal comma (the comma also delimits: fields re-paired), 2 header lines");
    assert_eq!(r.columns, ["t", "x", "y"]);
    // `0,133,1,-1,850`: x = 1 has no decimals, so the row cannot be paired.
    assert_eq!(r.skipped, [(7, "5 fields under 3 names: cannot pair decimal commas".to_string())]);
    assert_eq!(r.skip_kinds, [("ambiguous decimal comma".to_string(), 1)]);
}

#[test]
fn tracker_comma_decimal_comma_ambiguous() {
    let (e, msg) = error("tracker_comma_ambiguous.txt");
    assert!(matches!(e, ImportError::AmbiguousDecimalComma { line: 2, names: 3, .. }), "{e:?}");
    assert!(msg.starts_with("line 2: ") && msg.contains("tab or semicolon"), "{msg}");
}

#[test]
fn tracker_xy_track_with_pivot() {
    let opts = ImportOptions { pivot_xy: Some((0.0, 0.5)), ..Default::default() };
    let m = import_with("tracker6_xy_track.txt", &opts);
    // Rows as written: 0.0000 0.1478 0.0223 … 0.1333 -0.0993 0.0100
    ends(&m, 5, (0.0, 0.1333), (0.1478f64.atan2(0.5 - 0.0223), (-0.0993f64).atan2(0.5 - 0.0100)));
    assert!((m.phi_rad[0] - 0.3).abs() < 1e-3 && (m.phi_rad[4] + 0.2).abs() < 1e-3, "positive toward +x");
    let r = &m.report;
    assert_eq!((r.angle_column.as_str(), r.angle_unit, r.pivot), ("x, y", AngleUnit::Rad, Some((0.0, 0.5))));
    assert_eq!(r.summary(), "5 rows, time from 't', angle from track (x, y) about pivot (0, 0.5) in radians, no rows skipped");
    assert!(r.notes.iter().any(|n| n.contains("atan2(x − px, −(y − py))")));
}

#[test]
fn tracker_xy_track_without_pivot_fits_the_circle() {
    // Five points of the fixture lie on a circle of radius 0.5 about (0, 0.5).
    let m = import("tracker6_xy_track.txt");
    let c = m.report.circle.expect("fitted");
    assert!(c.centre.0.abs() < 2e-3 && (c.centre.1 - 0.5).abs() < 2e-3 && (c.radius - 0.5).abs() < 2e-3, "{c:?}");
    let with = import_with("tracker6_xy_track.txt", &ImportOptions { pivot_xy: Some((0.0, 0.5)), ..Default::default() });
    for (a, b) in m.phi_rad.iter().zip(&with.phi_rad) {
        assert!((a - b).abs() < 5e-3, "{a} vs {b}");
    }
}

#[test]
fn tracker_default_export_track_without_pivot() {
    // Tracker's default export: t, x, y of the bob (m, y up), pivot (0.120, 0.950), L = 0.800 m,
    // 25° decaying, 0.8 mm radial and 0.5 mm positional noise.
    let m = import("tracker_xy_no_pivot.txt");
    assert_eq!(m.t_s.len(), 240);
    let r = &m.report;
    let c = r.circle.expect("a fitted circle");
    assert!((c.centre.0 - 0.120).abs() < 0.005 && (c.centre.1 - 0.950).abs() < 0.01, "{c:?}");
    assert!((c.radius - 0.800).abs() < 0.01 && c.rms < 0.002 && !c.y_down, "{c:?}");
    assert_eq!(r.pivot, Some(c.centre));
    assert!(r.summary().contains("angle from track (x, y) about fitted pivot (0.1200, 0.94"), "{}", r.summary());
    let note = r.notes.iter().find(|n| n.starts_with("no pivot given: found by fitting the circle")).expect("a note on the pivot");
    assert!(note.contains("radius 0.79") && note.contains("scatter") && note.contains("RMS") && note.contains("--pivot X,Y"), "{note}");
    // Same sign convention as with a given pivot: positive toward +x, zero straight down.
    assert!((m.phi_rad[0] - 25f64.to_radians()).abs() < 0.01, "φ0 = {}", m.phi_rad[0].to_degrees());
    // A given pivot wins.
    let opts = ImportOptions { pivot_xy: Some((0.12, 0.95)), ..Default::default() };
    let m = import_with("tracker_xy_no_pivot.txt", &opts);
    assert_eq!((m.report.pivot, m.report.circle), (Some((0.12, 0.95)), None));
    // Image coordinates (y down): the fitted pivot lies above the points, the angle keeps its sign.
    let flipped: String = String::from_utf8(fixture("tracker_xy_no_pivot.txt"))
        .unwrap()
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            match f.as_slice() {
                [t, x, y] => format!("{t}\t{x}\t{}\n", -y.parse::<f64>().unwrap()),
                _ => format!("{l}\n"),
            }
        })
        .collect();
    let down = import_csv(flipped.as_bytes(), &ImportOptions::default()).unwrap();
    assert!(down.report.circle.is_some_and(|c| c.y_down));
    assert!(down.report.notes.iter().any(|n| n.contains("y axis points down")));
    let up = import("tracker_xy_no_pivot.txt");
    for (a, b) in up.phi_rad.iter().zip(&down.phi_rad) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

#[test]
fn tracker_empty_angle_beside_a_track_uses_the_track() {
    let m = import("tracker_xy_empty_theta.txt");
    assert_eq!(m.t_s.len(), 120);
    assert!(m.report.notes.iter().any(|n| n == "angle column 'θ' is empty: the angle is taken from the (x, y) track 'x', 'y' instead"), "{:?}", m.report.notes);
    assert!(m.report.circle.is_some_and(|c| (c.radius - 0.8).abs() < 1e-3));
    assert!((m.phi_rad[0] - 25f64.to_radians()).abs() < 2e-3);
    // A constant angle column likewise.
    let mut s = String::from("t\tx\ty\tθ\n");
    for i in 0..50 {
        let p = 0.4 * (i as f64 * 0.2).cos();
        s.push_str(&format!("{}\t{}\t{}\t0\n", i as f64 * 0.04, p.sin(), -p.cos()));
    }
    let m = import_csv(s.as_bytes(), &ImportOptions::default()).unwrap();
    assert!(m.report.notes.iter().any(|n| n.starts_with("angle column 'θ' is constant")), "{:?}", m.report.notes);
    assert!((m.phi_rad[0] - 0.4).abs() < 1e-9);
}

#[test]
fn tracker_track_not_on_a_circle_is_refused() {
    let (e, msg) = error("tracker_xy_not_circle.txt");
    assert!(matches!(e, ImportError::PivotNeeded { ref x, ref y, .. } if x == "x" && y == "y"), "{e:?}");
    assert!(msg.contains("columns 'x' and 'y'") && msg.contains("do not lie on a circle") && msg.contains("radius"), "{msg}");
    assert!(msg.contains("pivot_xy (--pivot X,Y") && msg.contains("--angle-column"), "{msg}");
    // With the pivot given it imports.
    let m = import_with("tracker_xy_not_circle.txt", &ImportOptions { pivot_xy: Some((0.0, 1.0)), ..Default::default() });
    assert_eq!(m.t_s.len(), 200);
}

// ---------------------------------------------------------------- Vernier, PASCO

#[test]
fn vernier_logger_pro_three_header_lines() {
    let m = import("vernier_loggerpro.txt");
    ends(&m, 4, (0.0, 0.06), (deg(15.0), deg(14.0)));
    let r = &m.report;
    assert_eq!(r.dialect, "tab-delimited, decimal point, 3 header lines");
    assert_eq!(r.columns, ["Time", "Angle", "Angular velocity"]);
    assert_eq!(r.column_units, ["s", "°", "°/s"]);
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str(), r.angle_unit), ("Time", "Angle", AngleUnit::Deg));
}

#[test]
fn vernier_graphical_analysis_run_prefix() {
    let m = import("vernier_ga_run1.csv");
    ends(&m, 3, (0.0, 0.1), (deg(-30.0), deg(-28.4)));
    let r = &m.report;
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str()), ("Run 1: Time (s)", "Run 1: Angle (°)"));
    assert_eq!(r.summary(), "3 rows, time from 'Run 1: Time (s)', angle from 'Run 1: Angle (°)' in degrees, no rows skipped");
}

#[test]
fn pasco_comma_with_blank_trailing_cells() {
    let m = import("pasco_comma.csv");
    ends(&m, 3, (0.0, 0.04), (0.2618, 0.2567));
    let r = &m.report;
    assert_eq!(r.angle_column, "Angle (rad) Run #1");
    assert_eq!(r.column_units, ["s", "rad", "rad/s"]);
    assert_eq!(r.skipped, [(5, "1 field only, no column 'Angle (rad) Run #1'".to_string())]);
}

#[test]
fn pasco_semicolon_decimal_comma() {
    let m = import("pasco_semicolon_decimal_comma.csv");
    ends(&m, 3, (0.0, 0.04), (0.2618, 0.2567));
    assert_eq!(m.report.dialect, "semicolon-delimited, decimal comma, 1 header line");
    assert_eq!(m.report.time_column, "Time (s) Run #1");
}

// ---------------------------------------------------------------- generic files

#[test]
fn plain_t_s_phi_deg() {
    let m = import("plain_t_s_phi_deg.csv");
    ends(&m, 5, (0.0, 0.04), (deg(10.0), deg(8.4)));
    assert!(m.report.notes.is_empty(), "{:?}", m.report.notes);
    assert_eq!(m.report.summary(), "5 rows, time from 't_s', angle from 'phi_deg' in degrees, no rows skipped");
}

#[test]
fn plain_tsv_without_units() {
    let m = import("plain.tsv");
    ends(&m, 4, (0.0, 0.3), (0.5, 0.11));
    let r = &m.report;
    assert_eq!(r.angle_unit, AngleUnit::Rad);
    assert!(
        r.notes.iter().any(|n| n == "'angle' has no unit; values stay within ±0.5, so read as radians; set angle_unit if they are degrees"),
        "{:?}",
        r.notes
    );
    let deg_opts = ImportOptions { angle_unit: Some(AngleUnit::Deg), ..Default::default() };
    let m = import_with("plain.tsv", &deg_opts);
    close(m.phi_rad[0], deg(0.5));
    // Large values without a unit can only be degrees.
    let m = import_csv(b"time\tangle\n0\t45\n1\t30\n", &ImportOptions::default()).unwrap();
    assert_eq!(m.report.angle_unit, AngleUnit::Deg);
    close(m.phi_rad[0], deg(45.0));
}

#[test]
fn bom_and_crlf() {
    let m = import("bom_crlf.csv");
    ends(&m, 3, (0.0, 1.0), (0.1, -0.02));
    assert_eq!(m.report.dialect, "comma-delimited, decimal point, UTF-8 with BOM, CRLF line ends, 1 header line");
    assert_eq!(m.report.columns[0], "Time (s)", "no BOM in the first name");
}

#[test]
fn utf16_with_bom_and_cr_only() {
    let m = import("utf16le_bom.txt");
    ends(&m, 3, (0.0, 0.2), (deg(12.0), deg(9.5)));
    assert_eq!(m.report.dialect, "tab-delimited, decimal point, UTF-16 LE with BOM, CRLF line ends, 1 header line");
    let m = import("utf16be_bom.txt");
    ends(&m, 2, (0.0, 0.1), (deg(12.0), deg(11.0)));
    assert_eq!(m.report.dialect, "semicolon-delimited, decimal comma, UTF-16 BE with BOM, 1 header line");
    let m = import("cr_only.csv");
    ends(&m, 3, (0.0, 0.2), (0.2, 0.0));
    assert!(m.report.dialect.contains("CR line ends"));
}

#[test]
fn millisecond_time_and_a_duplicate() {
    let m = import("ms_time.csv");
    ends(&m, 5, (0.0, 0.08), (0.30, 0.20));
    let r = &m.report;
    assert_eq!(r.time_unit, "ms");
    assert_eq!((r.rows_read, r.rows_skipped), (6, 1));
    assert_eq!(r.skipped, [(5, "time repeats 0.04 s (line 4) to 0.04 s".to_string())]);
    assert_eq!(r.summary(), "6 rows, time from 't_ms' in ms, angle from 'angle_rad' in radians, 1 row skipped (1 duplicate time)");
}

#[test]
fn markup_in_header_comes_back_verbatim() {
    let m = import("markup_header.csv");
    ends(&m, 3, (0.0, 0.2), (deg(5.0), deg(3.0)));
    let r = &m.report;
    assert_eq!(r.columns, ["t_s", "<img src=x onerror=alert(1)> (deg)", "<script>alert(2)</script>"]);
    assert_eq!(r.angle_column, "<img src=x onerror=alert(1)> (deg)");
    assert_eq!(r.column_units, ["s", "deg", ""]);
}

#[test]
fn encoder_counts_need_a_unit() {
    let (e, msg) = error("encoder_counts.csv");
    assert_eq!(e, ImportError::CountsNeedUnit { column: "counts".into() });
    assert!(msg.contains("column 'counts'") && msg.contains("angle_unit"), "{msg}");
    let opts = ImportOptions { angle_unit: Some(AngleUnit::Deg), ..Default::default() };
    let m = import_with("encoder_counts.csv", &opts);
    ends(&m, 4, (0.0, 3000e-6), (deg(1000.0), deg(982.0)));
    assert_eq!(m.report.time_unit, "µs");
    assert!(m.report.notes.iter().any(|n| n.contains("encoder counts; read as degrees as requested")));
}

#[test]
fn absolute_time_is_kept_and_said() {
    let m = import("absolute_time.csv");
    ends(&m, 10, (33.692, 34.142), (0.8, 0.7021));
    assert!(m.report.notes.iter().any(|n| n == "time starts at 33.692 s; kept as recorded (not shifted to zero)"), "{:?}", m.report.notes);
}

#[test]
fn ragged_rows_trailing_delimiters_apostrophes() {
    let m = import("ragged.csv");
    ends(&m, 4, (0.0, 0.5), (0.40, 0.25));
    let r = &m.report;
    assert_eq!(r.columns, ["Time (s)", "Angle (rad)", "Note"]);
    assert!(r.notes.iter().any(|n| n.contains("Excel text marker")));
    assert_eq!((r.rows_read, r.rows_skipped), (7, 3));
    let lines: Vec<usize> = r.skipped.iter().map(|s| s.0).collect();
    assert_eq!(lines, [4, 5, 7]);
    assert_eq!(r.skipped[2].1, "a text line inside the data");
    assert_eq!(r.summary(), "7 rows, time from 'Time (s)', angle from 'Angle (rad)' in radians, 3 rows skipped (1 short row, 1 empty cell, 1 text line)");
    close(m.t_s[2], 0.4); // the row with extra fields is used
}

#[test]
fn user_chosen_columns() {
    // Second tilt column instead of the first.
    let opts = ImportOptions { angle_column: Some(2), ..Default::default() };
    let m = import_with("phyphox_comma.csv", &opts);
    ends(&m, 4, (0.0, 0.04), (deg(-0.2), deg(-0.24)));
    assert_eq!(m.report.angle_column, "Tilt left/right (deg)");
    // Tracker multi: the second track's time column.
    let opts = ImportOptions { time_column: Some(3), angle_column: Some(1), ..Default::default() };
    let m = import_with("tracker6_multi.txt", &opts);
    assert_eq!(m.t_s.len(), 4);
    let (e, msg) = error_with("phyphox_comma.csv", &ImportOptions { angle_column: Some(7), ..Default::default() });
    assert!(matches!(e, ImportError::ColumnOutOfRange { index: 7, columns: 3, .. }), "{e:?}");
    assert!(msg.contains("angle_column = 7"), "{msg}");
    let (_, msg) = error_with("phyphox_comma.csv", &ImportOptions { time_column: Some(1), angle_column: Some(1), ..Default::default() });
    assert!(msg.contains("column 1 ('Tilt up/down (deg)')"), "{msg}");
}

#[test]
fn time_columns_found_or_refused() {
    // No header: the first column increases, the second is taken as the angle.
    let m = import_csv(b"0,0.1\n0.5,0.2\n1.0,0.3\n", &ImportOptions::default()).unwrap();
    assert_eq!(m.t_s, [0.0, 0.5, 1.0]);
    assert!(m.report.notes.iter().any(|n| n.contains("using the first column 'column 1' because it increases")));
    assert_eq!(m.report.dialect, "comma-delimited, decimal point, no header");
    // Named columns, none a time, but one rising by a steady step: that is the time.
    let m = import_csv(b"angle_rad,foo\n0.3,1\n0.2,2\n0.1,3\n", &ImportOptions::default()).unwrap();
    assert_eq!(m.t_s, [1.0, 2.0, 3.0]);
    assert!(m.report.notes.iter().any(|n| n == "no column is marked as time; using 'foo' because it rises by a steady step (1)"), "{:?}", m.report.notes);
    // None a time, none rising.
    let e = import_csv(b"angle_rad,foo\n0.3,1\n0.2,3\n0.1,2\n", &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, ImportError::NoTimeColumn { .. }));
    let msg = e.to_string();
    assert!(msg.contains("'angle_rad', 'foo'") && msg.contains("time_column"), "{msg}");
    // …unless the user says which.
    let opts = ImportOptions { time_column: Some(1), ..Default::default() };
    let m = import_csv(b"angle_rad,foo\n0.3,1\n0.2,3\n0.1,4\n", &opts).unwrap();
    assert_eq!(m.t_s, [1.0, 3.0, 4.0]);
    // No angle at all.
    let e = import_csv(b"t_s,voltage\n0,1\n1,2\n", &ImportOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no angle column") && e.to_string().contains("'voltage'"), "{e}");
    assert!(e.to_string().contains("--angle-column INDEX"), "{e}");
}

// ---------------------------------------------------------------- errors

#[test]
fn error_empty_file() {
    let (e, msg) = error("empty.csv");
    assert_eq!(e, ImportError::Empty);
    assert!(msg.contains("empty"));
    assert_eq!(import_csv(b" \n\r\n\t\n", &ImportOptions::default()).unwrap_err(), ImportError::Empty);
}

#[test]
fn error_header_only() {
    let (e, msg) = error("header_only.csv");
    assert_eq!(e, ImportError::NoData { header_lines: 1, last_line: 1 });
    assert!(msg.contains("line 1") && msg.contains("no data rows"), "{msg}");
}

#[test]
fn error_one_row() {
    let (e, msg) = error("one_row.csv");
    assert!(matches!(e, ImportError::TooFewRows { rows: 1, rows_read: 1, line: 2, .. }), "{e:?}");
    assert!(msg.starts_with("line 2:") && msg.contains("at least 2"), "{msg}");
}

#[test]
fn error_binary_garbage() {
    let (e, msg) = error("garbage.bin");
    assert!(matches!(e, ImportError::NotText { .. }), "{e:?}");
    assert!(msg.contains("line 3") && msg.contains("not a text file"), "{msg}");
}

#[test]
fn error_time_going_backwards() {
    let (e, msg) = error("backwards.csv");
    assert!(matches!(e, ImportError::TimeNotIncreasing { line: 6, prev_line: 5, out_of_order: 4, .. }), "{e:?}");
    assert!(msg.starts_with("line 6: column 't_s': time 0 s does not come after 0.3 s (line 5)"), "{msg}");
    // One stray row going backwards is skipped and counted instead.
    let m = import_csv(b"t_s,angle_rad\n0,1\n0.1,2\n0.05,3\n0.2,4\n", &ImportOptions::default()).unwrap();
    assert_eq!(m.t_s, [0.0, 0.1, 0.2]);
    assert_eq!(m.report.skipped, [(4, "time goes back from 0.1 s (line 3) to 0.05 s".to_string())]);
}

#[test]
fn error_duplicate_timestamps() {
    let (e, msg) = error("duplicates.csv");
    assert!(matches!(e, ImportError::TimeNotIncreasing { line: 3, prev_line: 2, out_of_order: 3, .. }), "{e:?}");
    assert!(msg.contains("line 3: column 't_s'") && msg.contains("(line 2)"), "{msg}");
}

#[test]
fn error_over_max_bytes() {
    let bytes = fixture("plain_t_s_phi_deg.csv");
    let opts = ImportOptions { max_bytes: 20, ..Default::default() };
    let e = import_csv(&bytes, &opts).unwrap_err();
    assert_eq!(e, ImportError::TooLarge { bytes: bytes.len(), max: 20 });
    assert!(e.to_string().contains("over the limit of 20 bytes"), "{e}");
    assert_eq!(ImportOptions::default().max_bytes, 64 * 1024 * 1024);
}

#[test]
fn error_non_numeric_cell() {
    let (e, msg) = error("non_numeric.csv");
    assert_eq!(e, ImportError::NotANumber { line: 17, column: "Angle (rad)".into(), text: "abc".into() });
    assert_eq!(msg, "line 17: column 'Angle (rad)': cannot read 'abc' as a number");
    let _: &dyn std::error::Error = &e;
}

// ---------------------------------------------------------------- robustness

#[test]
fn never_panics_on_mutated_fixtures() {
    let names = [
        "phyphox_comma.csv",
        "tracker6_multi.txt",
        "vernier_loggerpro.txt",
        "tracker_comma_decimal_comma.txt",
        "utf16le_bom.txt",
        "ragged.csv",
        "tracker6_xy_track.txt",
        "phyphox_gyroscope_comma.csv",
    ];
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for name in names {
        let base = fixture(name);
        for _ in 0..300 {
            let mut b = base.clone();
            for _ in 0..(next() % 6 + 1) {
                let i = (next() % b.len() as u64) as usize;
                match next() % 3 {
                    0 => b[i] = next() as u8,
                    1 => {
                        b.remove(i);
                    }
                    _ => b.insert(i, {
                        let pool = b",;\t\n\"'e-0.NaN";
                        pool[(next() % pool.len() as u64) as usize]
                    }),
                }
                if b.is_empty() {
                    break;
                }
            }
            let opts = ImportOptions { pivot_xy: Some((0.0, 0.0)), ..Default::default() };
            if let Ok(m) = import_csv(&b, &opts) {
                assert!(m.t_s.len() == m.phi_rad.len() || (m.phi_rad.is_empty() && m.t_s.len() == m.omega_rad_s.len()));
                assert!(m.t_s.windows(2).all(|w| w[1] > w[0]));
                assert!(m.t_s.iter().chain(&m.phi_rad).chain(&m.omega_rad_s).all(|v| v.is_finite()));
            }
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
mod prop {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = import_csv(&bytes, &ImportOptions::default());
        }

        #[test]
        fn arbitrary_csv_like_text_never_panics(s in "[0-9a-z,;\t \n\r.\"'eE+-]{0,300}") {
            if let Ok(m) = import_csv(s.as_bytes(), &ImportOptions::default()) {
                prop_assert!(m.t_s.windows(2).all(|w| w[1] > w[0]));
            }
        }
    }
}

#[test]
fn large_file_is_linear() {
    let mut s = String::from("t_s,angle_rad\n");
    for i in 0..200_000 {
        s.push_str(&format!("{},{}\n", i as f64 * 1e-3, (i as f64 * 1e-2).sin()));
    }
    let start = std::time::Instant::now();
    let m = import_csv(s.as_bytes(), &ImportOptions::default()).unwrap();
    assert_eq!(m.t_s.len(), 200_000);
    assert!(start.elapsed().as_secs() < 20, "took {:?}", start.elapsed());
}

// ---------------------------------------------------------------- integer time stamps

#[test]
fn integer_microseconds_without_header() {
    // An encoder log: µs stamps stepping by about 5,000 (200 Hz, jittered), angle in degrees.
    let m = import("integer_us_no_header.csv");
    assert_eq!(m.t_s.len(), 1000);
    let r = &m.report;
    assert_eq!(r.time_unit, "µs");
    close(m.t_s[1], 4996e-6);
    assert!((m.t_s[999] - 4.996).abs() < 0.01, "{}", m.t_s[999]);
    let note = r.notes.iter().find(|n| n.contains("whole numbers stepping by 5,000")).expect("a note on the unit");
    assert!(note.contains("read as µs") && note.contains("200.0 Hz") && note.contains("--time-unit s|ms|us"), "{note}");
    // The user's choice wins, as the page's would.
    let m = import_with("integer_us_no_header.csv", &ImportOptions { time_unit: Some(TimeUnit::Ms), ..Default::default() });
    assert_eq!(m.report.time_unit, "ms");
    close(m.t_s[1], 4.996);
    assert!(!m.report.notes.iter().any(|n| n.contains("whole numbers")));
}

#[test]
fn integer_milliseconds_without_header() {
    // Steps of 10: as µs that would be 100 kHz, so ms (100 Hz).
    let m = import("integer_ms_no_header.csv");
    assert_eq!((m.t_s.len(), m.report.time_unit.as_str()), (600, "ms"));
    close(m.t_s[1], 0.01);
    close(m.t_s[599], 5.99);
    assert!(m.report.notes.iter().any(|n| n.contains("stepping by 10 (median): read as ms, i.e. 100.0 Hz")), "{:?}", m.report.notes);
    let m = import_with("integer_ms_no_header.csv", &ImportOptions { time_unit: Some(TimeUnit::S), ..Default::default() });
    close(m.t_s[1], 10.0);
    // No unit makes a plausible sampling: the message says what to set.
    let steps: String = (0..20).map(|i| format!("{},{}\n", i * 100_000_000u64, i % 3)).collect();
    let e = import_csv(steps.as_bytes(), &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, ImportError::TimeUnitUnclear { step, .. } if step == 1e8), "{e:?}");
    assert!(e.to_string().contains("--time-unit s|ms|us"), "{e}");
}

// ---------------------------------------------------------------- settings above the data

#[test]
fn settings_key_value_lines_give_the_time() {
    let m = import("settings_key_value.txt");
    assert_eq!(m.t_s.len(), 400);
    close(m.t_s[1], 1.0 / 200.0);
    close(m.t_s[399], 399.0 / 200.0);
    close(m.phi_rad[0], deg(30.0));
    let r = &m.report;
    assert_eq!((r.time_rate_hz, r.angle_column.as_str(), r.angle_unit), (Some(200.0), "angle_deg", AngleUnit::Deg));
    assert_eq!(r.summary(), "400 rows, time from the sample rate 200 Hz, angle from 'angle_deg' in degrees, no rows skipped");
    assert!(r.notes.iter().any(|n| n == "no time column: t = row index / 200 Hz, from the settings' Sample rate = 200 Hz (line 2)"), "{:?}", r.notes);
    assert!(r.notes.iter().any(|n| n == "400 rows at 200 Hz last 2 s, as the settings' Duration = 2 s"), "{:?}", r.notes);
}

// ---------------------------------------------------------------- headers missing or misleading

#[test]
fn misleading_header_x_y_dx_dy() {
    // `x y dx dy` over time (s), angle (°) and two uncertainties.
    let m = import("misleading_x_y_dx_dy.txt");
    ends(&m, 300, (0.0, 11.96), (deg(50.0), m.phi_rad[299]));
    let r = &m.report;
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str(), r.angle_unit, r.pivot), ("x", "y", AngleUnit::Deg, None));
    assert!(r.notes.iter().any(|n| n.starts_with("the header names 'x' and 'y' like an (x, y) track, but 'x' rises by a steady step (0.04)")), "{:?}", r.notes);
    let n = r.notes.iter().find(|n| n.starts_with("angle from 'y'")).expect("a note on the angle");
    assert!(n.contains("'dx' small, positive and not oscillating: an uncertainty") && n.contains("'dy' small"), "{n}");
    // Another reading when asked for.
    let m = import_with("misleading_x_y_dx_dy.txt", &ImportOptions { angle_column: Some(3), ..Default::default() });
    assert_eq!((m.report.time_column.as_str(), m.report.angle_column.as_str()), ("x", "dy"));
}

#[test]
fn bare_columns_t_x_y_are_a_track() {
    let m = import("bare_t_x_y.csv");
    assert_eq!(m.t_s.len(), 300);
    let r = &m.report;
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str()), ("column 1", "column 2, column 3"));
    let c = r.circle.expect("fitted");
    assert!(c.centre.0.abs() < 0.005 && c.centre.1.abs() < 0.005 && (c.radius - 0.65).abs() < 0.005, "{c:?}");
    assert!(r.notes.iter().any(|n| n.starts_with("columns 'column 2' and 'column 3' are an (x, y) track")), "{:?}", r.notes);
    assert!((m.phi_rad[0] - deg(30.0)).abs() < 0.01);
}

#[test]
fn bare_columns_t_theta_r_take_the_angle_not_the_radius() {
    let m = import("bare_t_theta_r.csv");
    let r = &m.report;
    assert_eq!((r.angle_column.as_str(), r.angle_unit, r.pivot), ("column 2", AngleUnit::Rad, None));
    assert!(r.notes.iter().any(|n| n.contains("'column 3' hardly changes: a radius, not an angle")), "{:?}", r.notes);
    close(m.phi_rad[0], "0.52360".parse().unwrap()); // as written in the file: 30° to 5 decimals
    // Two oscillating columns and no track: the message lists both and names the options.
    let mut s = String::new();
    for i in 0..100 {
        let t = i as f64 * 0.05;
        s.push_str(&format!("{t},{},{}\n", (t * 3.0).sin(), (t * 7.0).cos() * 0.3));
    }
    let e = import_csv(s.as_bytes(), &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, ImportError::NoAngleColumn { ref candidates, .. } if candidates.len() == 2), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains("1 ('column 2'), 2 ('column 3')") && msg.contains("--angle-column INDEX") && msg.contains("--pivot X,Y"), "{msg}");
}

// ---------------------------------------------------------------- raw originals, as saved

fn raw(name: &str) -> Measurement {
    import(&format!("raw/{name}"))
}

fn converted(name: &str) -> Measurement {
    let bytes = std::fs::read(path(&format!("data/realdata/{name}"))).unwrap();
    import_csv(&bytes, &ImportOptions::default()).unwrap()
}

fn range(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

#[test]
fn raw_yyzcr_tracker_units_in_header_and_uncertainties() {
    let m = raw("yyzcr_pendulum_data_from_tracker.txt");
    let r = &m.report;
    assert_eq!((r.rows_read, r.rows_skipped, m.t_s.len()), (11_133, 0, 11_133));
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str(), r.angle_unit), ("t (seconds)", "θ (degrees)", AngleUnit::Deg));
    let c = converted("tracker_string_86deg_371s.csv");
    assert_eq!(c.t_s.len(), m.t_s.len());
    let ((a, b), (ca, cb)) = (range(&m.phi_rad), range(&c.phi_rad));
    assert!((a - ca).abs() < deg(1e-5) && (b - cb).abs() < deg(1e-5), "{:?} vs {:?}", (a, b), (ca, cb));
    assert!((m.t_s[11_132] - c.t_s[11_132]).abs() < 1e-6);
}

#[test]
fn raw_jlefebvre_x_y_header_over_time_angle_uncertainties() {
    let m = raw("jlefebvre_q2_data.csv");
    let r = &m.report;
    assert_eq!((r.rows_read, r.rows_skipped, m.t_s.len()), (4502, 0, 4502));
    assert_eq!((r.time_column.as_str(), r.angle_column.as_str(), r.angle_unit, r.pivot), ("X", "Y", AngleUnit::Rad, None));
    assert!(r.notes.iter().any(|n| n.contains("but 'X' rises by a steady step")), "{:?}", r.notes);
    let c = converted("tracker_heavy_bob_80deg_375s.csv");
    assert_eq!(c.t_s.len(), m.t_s.len());
    let ((a, b), (ca, cb)) = (range(&m.phi_rad), range(&c.phi_rad));
    // The converted file has the angle in degrees to 5 decimals.
    assert!((a - ca).abs() < deg(1e-5) && (b - cb).abs() < deg(1e-5), "{:?} vs {:?}", (a, b), (ca, cb));
    assert!(m.t_s.iter().zip(&c.t_s).all(|(x, y)| (x - y).abs() < 1e-6));
}

#[test]
fn raw_rotary_settings_header_and_one_angle_column() {
    let m = raw("rotary_arm_pendulum_free_swing_data_03.txt");
    let r = &m.report;
    assert_eq!((r.rows_read, r.rows_skipped, m.t_s.len()), (5000, 0, 5000));
    assert_eq!((r.time_rate_hz, r.angle_unit), (Some(1000.0), AngleUnit::Deg));
    for (i, t) in m.t_s.iter().enumerate() {
        assert_eq!(*t, i as f64 / 1000.0, "t = index / 1000 s");
    }
    close(m.phi_rad[0], deg(-45.27));
    assert!(r.notes.iter().any(|n| n == "settings above the data: trigger_start_deg = 45, sample_rate = 1000, duration_sec = 5 (lines 1–2)"), "{:?}", r.notes);
    assert!(r.notes.iter().any(|n| n == "5,000 rows at 1000 Hz last 5 s, as the settings' duration_sec = 5"), "{:?}", r.notes);
    // The converted file: angle × 0.990 and the first 0.124 s dropped.
    let c = converted("rotary_arm_encoder_1kHz_63deg.csv");
    assert_eq!(c.t_s.len(), 5000 - 124);
    for (k, (&t, &phi)) in c.t_s.iter().zip(&c.phi_rad).enumerate() {
        assert!((m.t_s[k + 124] - 0.124 - t).abs() < 1e-9);
        assert!((0.990 * m.phi_rad[k + 124] - phi).abs() < deg(6e-5), "row {k}: {} vs {}", 0.990 * m.phi_rad[k + 124], phi);
    }
}

#[test]
fn raw_originals_keep_their_attribution() {
    let s = std::fs::read_to_string(path("tests/fixtures/import/raw/SOURCES.md")).unwrap();
    for needle in
        ["jensen-benard/rotary-inverted-pendulum", "JLefebvre55/PHY180-Pendulum", "YYZ-CR/PHY180", "MIT, (c) 2020 Jayden Lefebvre", "MIT, (c) 2024 YYZ"]
    {
        assert!(s.contains(needle), "{needle}");
    }
}

// ---------------------------------------------------------------- the CLI's import flags

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn cli_import_flags_pivot_and_time_unit() {
    let run = |args: &[&str]| std::process::Command::new(env!("CARGO_BIN_EXE_pendulum")).args(args).current_dir(path("")).output().unwrap();
    let first_line = |o: &std::process::Output| String::from_utf8_lossy(&o.stdout).lines().next().unwrap_or("").to_owned();
    let f = "tests/fixtures/import/tracker_xy_no_pivot.txt";
    let o = run(&["diagnose", f, "--lumped", "--no-forecast"]);
    assert!(first_line(&o).contains("about fitted pivot (0.1200, 0.94"), "{}", first_line(&o));
    let o = run(&["diagnose", f, "--lumped", "--no-forecast", "--pivot", "0.12,0.95"]);
    assert!(first_line(&o).contains("about pivot (0.12, 0.95)"), "{}", first_line(&o));
    let o = run(&["diagnose", f, "--lumped", "--no-forecast", "--pivot", "-0.5,x"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("invalid --pivot: got '-0.5,x', expected X,Y"), "{}", String::from_utf8_lossy(&o.stderr));
    // Times in ms that the file does not mark (not whole numbers, so seconds would be assumed).
    let mut s = String::from("t,angle_deg\n");
    for i in 0..600 {
        let t = i as f64 * 10.5e-3;
        s.push_str(&format!("{},{}\n", i as f64 * 10.5, 30.0 * (-t / 20.0).exp() * (std::f64::consts::TAU * t / 1.5).cos()));
    }
    let tmp = std::env::temp_dir().join(format!("pendulum-import-ms-{}.csv", std::process::id()));
    std::fs::write(&tmp, s).unwrap();
    let o = run(&["diagnose", tmp.to_str().unwrap(), "--lumped", "--no-forecast", "--time-unit", "ms"]);
    let _ = std::fs::remove_file(&tmp);
    assert!(first_line(&o).contains("600 rows, time from 't' in ms"), "{} {}", first_line(&o), String::from_utf8_lossy(&o.stderr));
    let o = run(&["diagnose", f, "--lumped", "--time-unit", "h"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected s, ms or us"));
}
