//! `pendulum`: the command-line face of the physics core.
//!
//! Every subcommand validates its input and exits with code 2 and a message naming the parameter
//! on bad input; an integration that fails says at what time and why (exit code 1).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

use pendulum::model::{Control, Effect, Effects, Flow, FluidTorque, Initial, ParamError, Params};
use pendulum::sim::{self, SimError, SimOptions};

#[derive(Parser)]
#[command(name = "pendulum", version, about = "Plate pendulum in transient fluid flow: simulate the paper's models, reproduce its figures, optimise a harvester", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one run and write CSV (t_s, phi_rad, omega_rad_s, v0_m_s, power_w, energy_j, …).
    #[command(allow_negative_numbers = true)]
    Simulate(SimulateArgs),
    /// Regenerate the paper's figures (PNG and SVG) and the table of our numbers beside the paper's.
    #[command(allow_negative_numbers = true)]
    Paper(PaperArgs),
    /// Sweep spring c and generator b for the largest mean harvested power; table and heat map.
    #[command(allow_negative_numbers = true)]
    Sweep(SweepArgs),
    /// Diagnose the gap between the paper's model and a measured free decay: where it lies, which
    /// unmodelled effect causes it, how far it shrinks once the effect is added.
    #[command(allow_negative_numbers = true)]
    Diagnose(DiagnoseArgs),
    /// Blind test of the diagnosis on synthetic records with a hidden effect: confusion matrix,
    /// accuracy and timing.
    #[command(allow_negative_numbers = true)]
    Blind(BlindArgs),
    /// Track a bob in a folder of PNG/JPEG frames (name order) and write t_s,x_px,y_px,phi_deg,quality
    /// (φ from the hanging vertical about the fitted or given pivot, positive to the image's right).
    #[command(allow_negative_numbers = true)]
    Track(TrackArgs),
    /// Write synthetic PNG frames of a bob swinging as the simulator says, with times.txt and
    /// truth.csv, to test `track`.
    #[command(allow_negative_numbers = true)]
    RenderFrames(RenderFramesArgs),
    /// How far two records of the same swing agree (a video tracked here and in Tracker, a track
    /// and a sensor): φ difference after matching clocks, sign and zero.
    #[command(allow_negative_numbers = true)]
    Agree(AgreeArgs),
}

#[derive(Args)]
struct AgreeArgs {
    /// Record A (any file `diagnose` reads: the page's or `track`'s CSV, a Tracker export, …).
    a: PathBuf,
    /// Record B, matched to A: φ_A(t) ≈ g·φ_B(t + τ) + c.
    b: PathBuf,
    /// The largest clock difference τ searched, s.
    #[arg(long, default_value_t = 5.0, value_name = "S")]
    max_shift: f64,
}

#[derive(Args)]
struct DiagnoseArgs {
    /// The measured record (CSV/TSV from phyphox, Tracker, Vernier, PASCO or a plain t, φ file).
    file: PathBuf,
    /// Plate length L, pivot (top edge) to free edge, m (not needed with --lumped).
    #[arg(long, value_name = "M", required_unless_present = "lumped")]
    length: Option<f64>,
    /// Plate width B, m (not needed with --lumped).
    #[arg(long, value_name = "M", required_unless_present = "lumped")]
    width: Option<f64>,
    /// Plate mass m, kg (not needed with --lumped).
    #[arg(long, value_name = "KG", required_unless_present = "lumped")]
    mass: Option<f64>,
    /// Fluid density ρ, kg/m³.
    #[arg(long, default_value_t = 1.2, value_name = "KG_M3")]
    density: f64,
    /// Geometry-free mode for pendulums that are not the paper's plate: fit the natural frequency
    /// and a drag factor instead of C.
    #[arg(long)]
    lumped: bool,
    /// Start the model at this data time, s (default: detect the release).
    #[arg(long, value_name = "S")]
    t_start: Option<f64>,
    /// Time column (0-based) when the importer cannot tell.
    #[arg(long, value_name = "INDEX")]
    time_column: Option<usize>,
    /// Angle column (0-based) when the importer cannot tell.
    #[arg(long, value_name = "INDEX")]
    angle_column: Option<usize>,
    /// Unit of the angle column when the header does not say: deg or rad.
    #[arg(long, value_name = "UNIT")]
    angle_unit: Option<String>,
    /// Pivot of an (x, y) track, in the track's units (default: fitted to the circle the track
    /// moves on).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pivot: Option<String>,
    /// Unit of the time column, overriding the header and the guess for integer time stamps:
    /// s, ms or us.
    #[arg(long, value_name = "UNIT")]
    time_unit: Option<String>,
    /// Skip the forecast fits (faster).
    #[arg(long)]
    no_forecast: bool,
    /// Skip the detection limits of the effects not found (faster).
    #[arg(long)]
    no_limits: bool,
    /// Effects this rig cannot have, comma-separated (a rigid arm: conical_swing): not fitted,
    /// weighed or given a limit.
    #[arg(long, value_name = "EFFECT[,EFFECT]", value_delimiter = ',')]
    rule_out: Vec<Effect>,
    /// Instead of the report: fit every hypothesis the diagnosis fits again by multiple shooting
    /// (segments of 1.5 periods, each from the data's own state) and compare the two optima.
    /// It writes no plots (the audit has no report to plot).
    #[arg(long, conflicts_with = "plots")]
    audit_shooting: bool,
    /// Print one JSON object instead of the readable report.
    #[arg(long)]
    json: bool,
    /// Also write the diagnosis plots (fit, residuals, gap map) as PNG files with this prefix.
    #[arg(long, value_name = "PREFIX")]
    plots: Option<PathBuf>,
}

#[derive(Args)]
struct BlindArgs {
    /// Series seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Number of cases (effects cycle: none, then each effect in turn).
    #[arg(long, default_value_t = 40)]
    count: usize,
    /// The realistic series: 8–80 cycles, releases to 90°, phone video (12–60 Hz, jitter, dropped
    /// frames) or a 1 kHz encoder, real-rig dry friction, a hand that lifts and holds first.
    #[arg(long, conflicts_with = "gyroscope")]
    realistic: bool,
    /// The gyroscope series: a phone swinging as the bob, phyphox's angular-velocity export only
    /// (8–40 cycles, 100 or 200 Hz, 0.3–1.5°/s of noise), the gyroscope's bias among the effects.
    #[arg(long)]
    gyroscope: bool,
    /// Print one JSON object instead of the readable report.
    #[arg(long)]
    json: bool,
    /// Write case N's CSV here and print its truth, instead of running the test.
    #[arg(long, value_name = "FILE", requires = "case")]
    write_csv: Option<PathBuf>,
    /// The case to write with --write-csv.
    #[arg(long, value_name = "N")]
    case: Option<usize>,
    /// The calibration test: the realistic series with effects from clearly visible down to below
    /// the detection limit; prints the reliability table of the verdicts' stated probabilities
    /// (10 bins) against how often they were right.
    #[arg(long, conflicts_with_all = ["realistic", "gyroscope"])]
    calibration: bool,
    /// The misspecified series: lumped records made by physics and sensors the diagnoser does not
    /// contain (Stribeck and Dahl friction, drag ∝ |φ̇|^1.5–1.9, a stretching string, a conical
    /// start, lens distortion, a rolling shutter, dropped and doubled frames, a coarse encoder,
    /// a hand that pushes, a wandering zero), the base effect at 3–100 % of a real-rig magnitude;
    /// adds a table per mechanism. With --calibration, the reliability table of these cases.
    #[arg(long, conflicts_with_all = ["realistic", "gyroscope"])]
    misspecified: bool,
    /// With --calibration: also draw the reliability plot into this PNG.
    #[arg(long, value_name = "FILE", requires = "calibration")]
    plot: Option<PathBuf>,
    /// The detection-limit proof: --count realistic cases without a hidden effect; each limit a
    /// `none` verdict states is tested by injecting the effect into the same record at twice and
    /// at half the limit (targets: found in ≥ 90 % and ≤ 20 % of the trials).
    #[arg(long, conflicts_with_all = ["realistic", "gyroscope", "calibration", "write_csv"])]
    limits: bool,
    /// The advice check: --count cases of the classic series (with --realistic, the realistic
    /// one); every tie whose best experiment is expected to separate it by ΔBIC ≥ 10 is followed
    /// (the case made again under that experiment and diagnosed alone); target: resolved in
    /// ≥ 80 % of them.
    #[arg(long, conflicts_with_all = ["gyroscope", "calibration", "write_csv", "limits"])]
    advice: bool,
}

/// Fluid-torque form.
#[derive(Clone, Copy, ValueEnum)]
enum TorqueForm {
    /// Integral split where V_n changes sign along the plate.
    Exact,
    /// The paper's eq. (4): the sign of V_n at the tip for the whole plate.
    Paper,
}

/// The model: geometry, fluid, flow, spring, generator, control and effects. Defaults are the
/// inferred parameter set of docs/physics.md (the paper prints no plate dimensions).
#[derive(Args, Clone)]
struct ModelArgs {
    /// Plate length L, pivot (top edge) to free edge, m.
    #[arg(long, default_value_t = 0.4185, value_name = "M")]
    length: f64,
    /// Plate width B, m.
    #[arg(long, default_value_t = 0.10, value_name = "M")]
    width: f64,
    /// Plate mass m, kg.
    #[arg(long, default_value_t = 0.0498, value_name = "KG")]
    mass: f64,
    /// Fluid density ρ, kg/m³ (air 1.2, water 1000).
    #[arg(long, default_value_t = 1.2, value_name = "KG_M3")]
    density: f64,
    /// The paper's interaction coefficient C (drag coefficient 2(1+C)); −1 removes the fluid.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true, value_name = "C")]
    interaction: f64,
    /// Gravitational acceleration g, m/s².
    #[arg(long, default_value_t = 9.81, value_name = "M_S2")]
    gravity: f64,
    /// Flow V0(t): still | constant:v=M_S | harmonic:mean=,amp=,omega=,phase= | decaying:mean=,amp=,omega=,phase=,tau= | pulse:base=,peak=,start=,width=,period=,count=,rise= | poly:mean=,amps=a;b,omegas=w1;w2,phases=p1;p2 | table:t=0;1,v=0;5 | paper (10(1+sin 1.12t)). Units m/s, rad/s, rad, s.
    #[arg(long, default_value = "still", value_name = "SPEC", allow_hyphen_values = true)]
    flow: String,
    /// Flow from a CSV file of (time s, speed m/s) rows, linearly interpolated (overrides --flow).
    #[arg(long, value_name = "FILE")]
    flow_table: Option<PathBuf>,
    /// Spring c, N·m/rad.
    #[arg(long, default_value_t = 0.0, value_name = "NM_PER_RAD")]
    spring: f64,
    /// Generator coefficient b, N·m·s/rad (power P = b·φ̇²).
    #[arg(long, default_value_t = 0.0, value_name = "NMS_PER_RAD")]
    damper: f64,
    /// Control law: constant | omega[:b_on=,b_off=,area_on=,area_off=] | phi_omega[:…] | omega_vn[:…] | perforated:area_off=0.5[,signal=omega]. b in N·m·s/rad, areas as fractions of B.
    #[arg(long, default_value = "constant", value_name = "SPEC")]
    control: String,
    /// Unmodelled effect NAME=VALUE, repeatable (the names and units come from the effect table).
    #[arg(long = "effect", value_name = "NAME=VALUE", allow_hyphen_values = true, long_help = effect_help())]
    effects: Vec<String>,
    /// Fluid-torque form.
    #[arg(long, value_enum, default_value_t = TorqueForm::Exact)]
    fluid_torque: TorqueForm,
}

impl ModelArgs {
    fn params(&self) -> Result<Params, CliError> {
        let flow = match &self.flow_table {
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| CliError::Input(format!("cannot read --flow-table {}: {e}", path.display())))?;
                Flow::table_from_csv(&text)?
            }
            None => Flow::parse(&self.flow)?,
        };
        let mut effects = Effects::default();
        for e in &self.effects {
            effects.apply_spec(e, self.density, self.width, self.length)?;
        }
        let p = Params {
            length_m: self.length,
            width_m: self.width,
            mass_kg: self.mass,
            density_kg_m3: self.density,
            interaction_c: self.interaction,
            gravity_m_s2: self.gravity,
            spring_nm_per_rad: self.spring,
            damper_nms_per_rad: self.damper,
            fluid_torque: match self.fluid_torque {
                TorqueForm::Exact => FluidTorque::Exact,
                TorqueForm::Paper => FluidTorque::PaperTipSign,
            },
            flow,
            control: Control::parse(&self.control)?,
            effects,
        };
        p.validate()?;
        Ok(p)
    }
}

/// Initial state and run length.
#[derive(Args, Clone)]
struct RunArgs {
    /// Release angle φ₀ from the downward vertical, degrees (default: the inferred 29.7°).
    #[arg(long, default_value_t = 29.7, allow_negative_numbers = true, value_name = "DEG")]
    phi0_deg: f64,
    /// Initial angular velocity φ̇₀, rad/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_name = "RAD_S")]
    omega0: f64,
    /// End time, s.
    #[arg(long, default_value_t = 10.0, value_name = "S")]
    t_end: f64,
    /// Output interval, s.
    #[arg(long, default_value_t = 0.001, value_name = "S")]
    dt_out: f64,
    /// Relative tolerance of the adaptive integrator.
    #[arg(long, default_value_t = 1e-8, allow_hyphen_values = true)]
    rtol: f64,
    /// Step budget of the integrator.
    #[arg(long, default_value_t = 5_000_000)]
    max_steps: u64,
}

impl RunArgs {
    fn initial(&self) -> Initial {
        Initial { phi_rad: self.phi0_deg.to_radians(), omega_rad_s: self.omega0 }
    }
    fn options(&self) -> SimOptions {
        SimOptions { t_end_s: self.t_end, dt_out_s: self.dt_out, rtol: self.rtol, max_steps: self.max_steps }
    }
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    run: RunArgs,
    /// Write the CSV here instead of standard output.
    #[arg(long, short, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Window for the mean power, "T0,T1" in s (default: the whole run).
    #[arg(long, value_name = "T0,T1")]
    window: Option<String>,
    /// Print a summary (periods, energy, steps) to standard error.
    #[arg(long)]
    summary: bool,
    /// Add Gaussian noise of this standard deviation to the φ column, degrees (a synthetic
    /// measurement; see also `pendulum blind`).
    #[arg(long, default_value_t = 0.0, value_name = "DEG")]
    noise_deg: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
struct PaperArgs {
    /// Folder for the figures (PNG and SVG).
    #[arg(long, default_value = "docs/figures", value_name = "DIR")]
    out_dir: PathBuf,
    /// Where to write the side-by-side table (Markdown); "-" for standard output.
    #[arg(long, default_value = "-", value_name = "FILE")]
    numbers: String,
}

#[derive(Args)]
struct SweepArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    run: RunArgs,
    /// Generator coefficients b to try: "MIN,MAX,COUNT" in N·m·s/rad.
    #[arg(long, default_value = "0.001,0.2,12", value_name = "MIN,MAX,N")]
    b_range: String,
    /// Spring constants c to try: "MIN,MAX,COUNT" in N·m/rad.
    #[arg(long, default_value = "0.05,2,12", value_name = "MIN,MAX,N")]
    c_range: String,
    /// Average the power over t ≥ this time, s (skip the start-up transient).
    #[arg(long, default_value_t = 10.0, value_name = "S")]
    settle: f64,
    /// Refine the best grid point with a Nelder–Mead search.
    #[arg(long)]
    refine: bool,
    /// Write the table (CSV: b, c, mean power) here; default standard output.
    #[arg(long, short, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Write the heat map here (.png or .svg).
    #[arg(long, value_name = "FILE")]
    heat_map: Option<PathBuf>,
}

/// What went wrong, and with which exit code.
enum CliError {
    /// Bad input: exit code 2.
    Input(String),
    /// A failed computation: exit code 1.
    Run(String),
}

impl From<ParamError> for CliError {
    fn from(e: ParamError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<SimError> for CliError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Param(p) => CliError::Input(p.to_string()),
            SimError::Integrate(i) => CliError::Run(i.to_string()),
        }
    }
}

fn parse_pair(flag: &str, text: &str) -> Result<(f64, f64), CliError> {
    let bad = || CliError::Input(format!("invalid {flag}: got '{text}', expected two numbers T0,T1 in s with T0 < T1"));
    let (a, b) = text.split_once(',').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(bad());
    }
    Ok((a, b))
}

fn parse_range(flag: &str, text: &str, unit: &str) -> Result<Vec<f64>, CliError> {
    let bad = || CliError::Input(format!("invalid {flag}: got '{text}', expected MIN,MAX,COUNT with 0 ≤ MIN ≤ MAX (in {unit}) and COUNT from 1 to 200"));
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(bad());
    }
    let lo: f64 = parts[0].parse().map_err(|_| bad())?;
    let hi: f64 = parts[1].parse().map_err(|_| bad())?;
    let n: usize = parts[2].parse().map_err(|_| bad())?;
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi >= lo && (1..=200).contains(&n)) {
        return Err(bad());
    }
    Ok(if n == 1 { vec![lo] } else { (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect() })
}

fn write_out(path: &Option<PathBuf>, text: &str) -> Result<(), CliError> {
    match path {
        Some(p) => std::fs::write(p, text).map_err(|e| CliError::Input(format!("cannot write {}: {e}", p.display()))),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes()).map_err(|e| CliError::Run(format!("cannot write to standard output: {e}")))
        }
    }
}

fn simulate(a: &SimulateArgs) -> Result<(), CliError> {
    let params = a.model.params()?;
    let window = a.window.as_deref().map(|w| parse_pair("--window", w)).transpose()?;
    if !(a.noise_deg >= 0.0 && a.noise_deg <= 90.0) {
        return Err(CliError::Input(format!("invalid --noise-deg: got {}, expected a number in [0, 90] deg", a.noise_deg)));
    }
    let mut tr = sim::simulate(&params, &a.run.initial(), &a.run.options())?;
    if a.noise_deg > 0.0 {
        pendulum::diagnose::blind::add_noise(&mut tr.phi_rad, a.noise_deg.to_radians(), a.seed);
    }
    write_out(&a.out, &tr.to_csv())?;
    if a.summary {
        let (t0, t1) = window.unwrap_or((0.0, a.run.t_end));
        let mut e = std::io::stderr().lock();
        let s = tr.stats;
        let _ = writeln!(e, "rows: {}", tr.len());
        if let Some(t) = tr.first_period_s() {
            let _ = writeln!(e, "first full period: {t:.6} s");
        }
        let _ = writeln!(e, "extrema: {}, mode changes: {}", tr.extrema.len(), tr.mode_changes.len());
        let _ = writeln!(
            e,
            "harvested energy: {:.6e} J, mean power over [{t0}, {t1}] s: {:.6e} W",
            tr.energy_j.last().copied().unwrap_or(0.0),
            tr.mean_power_w(t0, t1).unwrap_or(0.0)
        );
        let _ = writeln!(e, "energy balance error: {:.3e} J", tr.energy_balance_error_j());
        let _ = writeln!(e, "integrator: {} steps ({} rejected), {} evaluations, {} events", s.steps(), s.rejected, s.rhs_evals, s.events);
    }
    Ok(())
}

fn paper(a: &PaperArgs) -> Result<(), CliError> {
    let report = pendulum::paper::reproduce(&a.out_dir).map_err(CliError::Run)?;
    if a.numbers == "-" {
        write_out(&None, &report)
    } else {
        write_out(&Some(PathBuf::from(&a.numbers)), &report)?;
        eprintln!("wrote {} and figures in {}", a.numbers, a.out_dir.display());
        Ok(())
    }
}

fn sweep(a: &SweepArgs) -> Result<(), CliError> {
    let params = a.model.params()?;
    let b = parse_range("--b-range", &a.b_range, "N·m·s/rad")?;
    let c = parse_range("--c-range", &a.c_range, "N·m/rad")?;
    if !(a.settle >= 0.0 && a.settle < a.run.t_end) {
        return Err(CliError::Input(format!("invalid --settle: got {}, expected a time in [0, --t-end = {}) s", a.settle, a.run.t_end)));
    }
    if let Some(path) = &a.heat_map {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("png") | Some("svg")) {
            return Err(CliError::Input(format!("invalid --heat-map: got '{}', expected a file name ending in .png or .svg", path.display())));
        }
    }
    let mut opts = a.run.options();
    opts.dt_out_s = opts.dt_out_s.max(0.01);
    let res = pendulum::sweep::sweep(&params, &a.run.initial(), &opts, &b, &c, a.settle, a.refine)?;
    if res.failed == res.runs {
        let why = pendulum::sweep::mean_power(&params, &a.run.initial(), &opts, b[0], c[0], a.settle).err().map(|e| e.to_string()).unwrap_or_default();
        return Err(CliError::Run(format!("every one of the {} runs failed; the first: {why}", res.runs)));
    }
    write_out(&a.out, &res.to_csv())?;
    eprintln!(
        "best: b = {:.5} N·m·s/rad, c = {:.5} N·m/rad, mean power {:.5e} W ({} runs{})",
        res.best.0,
        res.best.1,
        res.best.2,
        res.runs,
        if res.failed > 0 { format!(", {} failed", res.failed) } else { String::new() }
    );
    if let Some(path) = &a.heat_map {
        pendulum::sweep::save_heat_map(&res, path).map_err(CliError::Run)?;
        eprintln!("heat map: {}", path.display());
    }
    Ok(())
}

/// The importer's options from the import flags (`--time-column`, `--angle-column`,
/// `--angle-unit deg|rad`, `--pivot X,Y`, `--time-unit s|ms|us`): the page's import choices and
/// the time unit.
fn import_options(
    time_column: Option<usize>,
    angle_column: Option<usize>,
    angle_unit: Option<&str>,
    pivot: Option<&str>,
    time_unit: Option<&str>,
) -> Result<pendulum::data::ImportOptions, CliError> {
    use pendulum::data::{AngleUnit, ImportOptions, TimeUnit};
    let angle_unit = match angle_unit {
        None => None,
        Some("deg") | Some("degrees") => Some(AngleUnit::Deg),
        Some("rad") | Some("radians") => Some(AngleUnit::Rad),
        Some(o) => return Err(CliError::Input(format!("invalid --angle-unit: got '{o}', expected deg or rad"))),
    };
    let pivot_xy = match pivot {
        None => None,
        Some(p) => {
            let v: Vec<Option<f64>> = p.split(',').map(|s| s.trim().parse::<f64>().ok().filter(|v| v.is_finite())).collect();
            match v.as_slice() {
                [Some(x), Some(y)] => Some((*x, *y)),
                _ => {
                    return Err(CliError::Input(format!("invalid --pivot: got '{p}', expected X,Y (two finite numbers in the track's units, e.g. 0.12,0.95)")));
                }
            }
        }
    };
    let time_unit = match time_unit {
        None => None,
        Some(u) => Some(TimeUnit::parse(u).ok_or_else(|| CliError::Input(format!("invalid --time-unit: got '{u}', expected s, ms or us")))?),
    };
    Ok(ImportOptions { time_column, angle_column, angle_unit, pivot_xy, time_unit, ..ImportOptions::default() })
}

fn diagnose(a: &DiagnoseArgs) -> Result<(), CliError> {
    use pendulum::data::import_csv;
    use pendulum::diagnose::{DiagnoseOptions, diagnose};
    let bytes = std::fs::read(&a.file).map_err(|e| CliError::Input(format!("cannot read {}: {e}", a.file.display())))?;
    let opts = import_options(a.time_column, a.angle_column, a.angle_unit.as_deref(), a.pivot.as_deref(), a.time_unit.as_deref())?;
    let m = import_csv(&bytes, &opts).map_err(|e| CliError::Input(format!("{}: {e}", a.file.display())))?;
    let d = Params::default();
    let params = Params {
        length_m: a.length.unwrap_or(d.length_m),
        width_m: a.width.unwrap_or(d.width_m),
        mass_kg: a.mass.unwrap_or(d.mass_kg),
        density_kg_m3: a.density,
        ..d
    };
    params.validate()?;
    let dopts = DiagnoseOptions {
        lumped: a.lumped,
        t_start_s: a.t_start,
        no_forecast: a.no_forecast,
        no_limits: a.no_limits,
        no_geometry: a.length.is_none() || a.width.is_none() || a.mass.is_none(),
        ruled_out: a.rule_out.clone(),
    };
    if a.audit_shooting {
        let audit = pendulum::diagnose::audit::shooting_audit(&m, &params, &dopts).map_err(|e| CliError::Run(e.to_string()))?;
        let text = if a.json { format!("{}\n", serde_json::to_value(&audit).map_err(|e| CliError::Run(e.to_string()))?) } else { audit.to_text() };
        return write_out(&None, &text);
    }
    let diag = diagnose(&m, &params, &dopts).map_err(|e| CliError::Run(e.to_string()))?;
    if a.json {
        let mut v = serde_json::to_value(&diag).map_err(|e| CliError::Run(e.to_string()))?;
        v["import"] = serde_json::Value::String(m.report.summary());
        write_out(&None, &format!("{}\n", v))?;
    } else {
        write_out(&None, &format!("Read {}: {}\n\n{}", a.file.display(), m.report.summary(), diag.to_text()))?;
    }
    if let Some(prefix) = &a.plots {
        let files = pendulum::diagnose::plots::save(&diag, prefix).map_err(CliError::Run)?;
        eprintln!("plots: {}", files.join(", "));
    }
    Ok(())
}

fn blind(a: &BlindArgs) -> Result<(), CliError> {
    use pendulum::diagnose::blind;
    if !(1..=10_000).contains(&a.count) {
        return Err(CliError::Input(format!("invalid --count: got {}, expected 1 to 10000", a.count)));
    }
    let style = if a.realistic {
        blind::Style::Realistic
    } else if a.gyroscope {
        blind::Style::Gyroscope
    } else if a.calibration {
        blind::Style::Calibration
    } else {
        blind::Style::Classic
    };
    if let (Some(path), Some(n), true) = (&a.write_csv, a.case, a.misspecified) {
        let m = pendulum::diagnose::misspec::generate(a.seed, n);
        write_out(&Some(path.clone()), &m.case.csv)?;
        eprintln!("case {n}: truth {}; mechanisms {:?}; diagnose with --lumped", m.case.truth.effect, m.mechanisms);
        return Ok(());
    }
    if let (Some(path), Some(n)) = (&a.write_csv, a.case) {
        let c = blind::generate_styled(a.seed, n, style);
        write_out(&Some(path.clone()), &c.csv)?;
        let g = &c.geometry;
        eprintln!("case {n}: truth {} = {:e}; geometry --length {} --width {} --mass {}", c.truth.effect, c.truth.value, g.length_m, g.width_m, g.mass_kg);
        return Ok(());
    }
    let start = std::time::Instant::now();
    let now = move || start.elapsed().as_secs_f64() * 1e3;
    // A proof's progress on stderr, then its JSON or its text on stdout.
    let progress = |what: &'static str| {
        move |i: usize, n: usize| {
            if !a.json {
                eprint!("\r{what} {i}/{n}");
            }
        }
    };
    let emit = |json: serde_json::Result<String>, text: &dyn Fn() -> String| -> Result<(), CliError> {
        if a.json {
            return write_out(&None, &format!("{}\n", json.map_err(|e| CliError::Run(e.to_string()))?));
        }
        eprintln!();
        write_out(&None, &text())
    };
    if a.limits {
        let proof = blind::limits_proof(a.seed, a.count, &now, progress("base case"));
        return emit(serde_json::to_string(&proof), &|| proof.to_text());
    }
    if a.advice {
        let proof = blind::advice_proof(a.seed, a.count, a.realistic, &now, progress("case"));
        return emit(serde_json::to_string(&proof), &|| proof.to_text());
    }
    let (report, misspecified) = if a.misspecified {
        let (r, cases) = pendulum::diagnose::misspec::run(a.seed, a.count, &now, progress("case"));
        (r, Some(cases))
    } else {
        (blind::run_styled(a.seed, a.count, style, &now, progress("case")), None)
    };
    if !a.json {
        eprintln!();
    }
    let text = || {
        let mut t = report.to_text();
        if let Some(cases) = &misspecified {
            t.push_str("\nper mechanism (a case with two counts in both rows):\n");
            t.push_str(&pendulum::diagnose::misspec::by_mechanism(&report, cases));
        }
        t
    };
    if a.calibration {
        let bins = report.calibration(10);
        if let Some(path) = &a.plot {
            reliability_plot(path, &bins)?;
        }
        if a.json {
            return write_out(&None, &format!("{}\n", serde_json::to_string(&bins).map_err(|e| CliError::Run(e.to_string()))?));
        }
        let mut t = format!("{}\nstated probability of the verdict against how often it was right ({} cases):\n", text(), report.results.len());
        t.push_str("bin        cases  stated  observed  difference\n");
        for b in &bins {
            let diff = (b.observed - b.stated) * 100.0;
            t.push_str(&format!(
                "{:.1}–{:.1}  {:>6}  {:>6}  {:>8}  {:>10}\n",
                b.lo,
                b.hi,
                b.count,
                if b.count > 0 { format!("{:.3}", b.stated) } else { "–".into() },
                if b.count > 0 { format!("{:.3}", b.observed) } else { "–".into() },
                if b.count > 0 { format!("{diff:+.1} pp{}", if b.count >= 20 && diff.abs() > 7.0 { " (!)" } else { "" }) } else { "–".into() }
            ));
        }
        // The posteriors before the recalibration, and the map's fit to these cases.
        let mut raw = report.clone();
        for r in &mut raw.results {
            r.probability = r.posterior;
        }
        let raw_bins: Vec<String> = raw
            .calibration(10)
            .iter()
            .filter(|b| b.count > 0)
            .map(|b| format!("{:.1}–{:.1}: {} at {:.3}, right {:.3}", b.lo, b.hi, b.count, b.stated, b.observed))
            .collect();
        t.push_str(&format!(
            "the posteriors before the recalibration: {}
",
            raw_bins.join("; ")
        ));
        use pendulum::diagnose::recalibrate::{PLATT_A, PLATT_B};
        t.push_str(&match report.recalibration_fit() {
            Some((fa, fb)) => format!("the recalibration map fitted to these cases: a = {fa:.3}, b = {fb:.3} (the diagnosis uses a = {PLATT_A}, b = {PLATT_B}: --misspecified --seed 1 --count 400)\n"),
            None => "the recalibration map cannot be fitted to these cases (too few, or all right or all wrong)\n".into(),
        });
        return write_out(&None, &t);
    }
    if a.json {
        write_out(&None, &format!("{}\n", serde_json::to_string(&report).map_err(|e| CliError::Run(e.to_string()))?))
    } else {
        write_out(&None, &text())
    }
}

/// The reliability plot: observed frequency against stated probability per bin, the diagonal
/// for reference.
fn reliability_plot(path: &std::path::Path, bins: &[pendulum::diagnose::blind::CalibrationBin]) -> Result<(), CliError> {
    use pendulum::plot::*;
    let used: Vec<_> = bins.iter().filter(|b| b.count > 0).collect();
    let x: Vec<f64> = used.iter().map(|b| b.stated).collect();
    let y: Vec<f64> = used.iter().map(|b| b.observed).collect();
    let diag = [0.0, 1.0];
    let chart = LineChart {
        title: "Reliability of the verdict's probability".into(),
        x_label: "stated probability".into(),
        y_label: "observed frequency right".into(),
        series: vec![
            Series { label: "perfect calibration".into(), x: &diag, y: &diag, style: SeriesStyle::Line { color: (110, 110, 110), width: 1, dashed: true } },
            Series { label: "bins (blind cases)".into(), x: &x, y: &y, style: SeriesStyle::Points { color: (200, 60, 30), size: 5 } },
        ],
        x_range: Some((0.0, 1.0)),
        y_range: Some((0.0, 1.0)),
        ..Default::default()
    };
    save_png(path, 700, 600, |area| draw_line_chart::<_, ()>(area, &chart).map(|_| ())).map_err(|e| CliError::Run(e.0))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Simulate(a) => simulate(a),
        Command::Paper(a) => paper(a),
        Command::Sweep(a) => sweep(a),
        Command::Diagnose(a) => diagnose(a),
        Command::Blind(a) => blind(a),
        Command::Track(a) => track(a),
        Command::RenderFrames(a) => render_frames(a),
        Command::Agree(a) => agree(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(CliError::Run(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}

/// The `--effect` help: every effect of the table with its CLI unit and what it adds.
fn effect_help() -> String {
    let rows: Vec<String> = Effect::ALL
        .iter()
        .map(|e| {
            let i = e.info();
            let extra = if *e == Effect::AddedInertia { ", or `theory` for ρπB²L³/12" } else { "" };
            format!("{} ({}{extra}): {}", i.name, i.cli_unit, i.description)
        })
        .collect();
    format!(
        "Unmodelled effect NAME=VALUE, repeatable: {}. gyro_bias acts on the gyroscope reading a fit to an angular-velocity record compares with, not on the φ̇ column written here, which is the true motion.",
        rows.join("; ")
    )
}

#[derive(Args)]
struct TrackArgs {
    /// Folder of frames (.png, .jpg, .jpeg), taken in file-name order (zero-pad the numbers).
    frames_dir: PathBuf,
    /// The bob's centre in the first frame, px from the left and from the top.
    #[arg(long, value_name = "X,Y")]
    bob: String,
    /// The pivot, px from the left and from the top (default: fitted to the track's circle).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pivot: Option<String>,
    /// Frame rate: frame i is at i / N s.
    #[arg(long, value_name = "N", conflicts_with = "times", required_unless_present = "times")]
    fps: Option<f64>,
    /// One time in seconds per line, one line per frame (the frames' timestamps).
    #[arg(long, value_name = "FILE")]
    times: Option<PathBuf>,
    /// Radius of the disc template, px (default: the bob's radius plus a few px).
    #[arg(long, value_name = "PX")]
    template: Option<usize>,
    /// Output CSV (default: standard output).
    #[arg(short, long, value_name = "OUT.csv")]
    output: Option<PathBuf>,
}

#[derive(Args)]
struct RenderFramesArgs {
    /// Folder to write frame_00000.png …, times.txt and truth.csv into (created).
    out_dir: PathBuf,
    /// Frame width, px.
    #[arg(long, default_value_t = 1280)]
    width: usize,
    /// Frame height, px.
    #[arg(long, default_value_t = 720)]
    height: usize,
    /// Frames per second.
    #[arg(long, default_value_t = 60.0)]
    fps: f64,
    /// Length of the clip, s (the release is at t = 0).
    #[arg(long, default_value_t = 5.0)]
    seconds: f64,
    /// Seed of the background texture, noise and flicker.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Sensor noise, grey levels RMS.
    #[arg(long, default_value_t = 2.0)]
    noise: f64,
    /// Lighting flicker, relative RMS of the frame gain.
    #[arg(long, default_value_t = 0.0)]
    flicker: f64,
    /// Camera tilt, degrees.
    #[arg(long, default_value_t = 0.0)]
    tilt: f64,
}

/// `X,Y` in pixels: two finite numbers.
fn parse_xy(flag: &str, text: &str) -> Result<(f64, f64), CliError> {
    let bad = || CliError::Input(format!("invalid {flag}: got '{text}', expected X,Y in px (two numbers, origin at the top left, e.g. 640,400)"));
    let (a, b) = text.split_once(',').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad());
    }
    Ok((a, b))
}

/// The frame files of a folder in name order.
fn frame_files(dir: &std::path::Path) -> Result<Vec<PathBuf>, CliError> {
    let rd = std::fs::read_dir(dir).map_err(|e| CliError::Input(format!("cannot read the frames folder {}: {e}", dir.display())))?;
    let mut files = Vec::new();
    for e in rd {
        let p = e.map_err(|e| CliError::Input(format!("cannot read the frames folder {}: {e}", dir.display())))?.path();
        let ext = p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if p.is_file() && matches!(ext.as_deref(), Some("png" | "jpg" | "jpeg")) {
            files.push(p);
        }
    }
    files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    if files.is_empty() {
        return Err(CliError::Input(format!("no PNG or JPEG frames (.png, .jpg, .jpeg) in {}", dir.display())));
    }
    Ok(files)
}

/// One time in seconds per non-empty line.
fn read_times(path: &std::path::Path) -> Result<Vec<f64>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError::Input(format!("cannot read the times file {}: {e}", path.display())))?;
    let mut times = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() {
            continue;
        }
        match l.parse::<f64>() {
            Ok(t) if t.is_finite() => times.push(t),
            _ => return Err(CliError::Input(format!("{} line {}: '{l}' is not a time in seconds", path.display(), i + 1))),
        }
    }
    Ok(times)
}

/// A decoded frame: bytes, size, channels (8-bit; 16-bit images are reduced to 8-bit RGB).
fn load_frame(path: &std::path::Path) -> Result<(Vec<u8>, usize, usize, usize), CliError> {
    use image::DynamicImage;
    let img = image::open(path).map_err(|e| CliError::Input(format!("{}: cannot decode the frame: {e}", path.display())))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    Ok(match img {
        DynamicImage::ImageLuma8(b) => (b.into_raw(), w, h, 1),
        DynamicImage::ImageLumaA8(b) => (b.into_raw(), w, h, 2),
        DynamicImage::ImageRgb8(b) => (b.into_raw(), w, h, 3),
        DynamicImage::ImageRgba8(b) => (b.into_raw(), w, h, 4),
        other => (other.to_rgb8().into_raw(), w, h, 3),
    })
}

fn agree(a: &AgreeArgs) -> Result<(), CliError> {
    let read = |p: &PathBuf| -> Result<pendulum::data::Measurement, CliError> {
        let bytes = std::fs::read(p).map_err(|e| CliError::Input(format!("cannot read {}: {e}", p.display())))?;
        let m = pendulum::data::import_csv(&bytes, &Default::default()).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?;
        eprintln!("Read {}: {}", p.display(), m.report.summary());
        Ok(m)
    };
    let (ma, mb) = (read(&a.a)?, read(&a.b)?);
    let r = pendulum::track::agree::agree(&ma, &mb, a.max_shift).map_err(CliError::Input)?;
    println!("{}", r.describe());
    Ok(())
}

fn track(a: &TrackArgs) -> Result<(), CliError> {
    use pendulum::track::{Frame, TrackOptions, Tracker};
    let bob = parse_xy("--bob", &a.bob)?;
    let pivot = a.pivot.as_deref().map(|p| parse_xy("--pivot", p)).transpose()?;
    if let Some(fps) = a.fps
        && !(fps > 0.0 && fps.is_finite())
    {
        return Err(CliError::Input(format!("invalid --fps: got {fps}, expected a frame rate > 0")));
    }
    let files = frame_files(&a.frames_dir)?;
    let times = match (&a.times, a.fps) {
        (Some(p), _) => {
            let t = read_times(p)?;
            if t.len() != files.len() {
                return Err(CliError::Input(format!(
                    "{}: {} times for {} frames in {} (one time per frame)",
                    p.display(),
                    t.len(),
                    files.len(),
                    a.frames_dir.display()
                )));
            }
            t
        }
        (None, Some(fps)) => (0..files.len()).map(|i| i as f64 / fps).collect(),
        (None, None) => return Err(CliError::Input("give --fps N or --times FILE".to_owned())),
    };
    let opts = TrackOptions { template_half_px: a.template, ..TrackOptions::default() };
    let frame = |i: usize, d: &(Vec<u8>, usize, usize, usize)| -> Result<(), CliError> {
        Frame::new(d.1, d.2, d.3, &d.0).map(|_| ()).map_err(|e| CliError::Input(format!("{}: {e}", files[i].display())))
    };
    let first = load_frame(&files[0])?;
    frame(0, &first)?;
    let mut tracker = Tracker::new(&Frame { width: first.1, height: first.2, channels: first.3, data: &first.0 }, times[0], bob, &opts)
        .map_err(|e| CliError::Input(format!("{}: {e}", files[0].display())))?;
    let (w, h) = (first.1, first.2);
    // Pictures that repeat the previous frame's (doubled frames), for the frame clock's line.
    let mut repeated = vec![false];
    let mut prev = first.0;
    for (i, path) in files.iter().enumerate().skip(1) {
        let d = load_frame(path)?;
        frame(i, &d)?;
        repeated.push(pendulum::track::clock::repeats(&prev, &d.0, 7));
        tracker
            .push(&Frame { width: d.1, height: d.2, channels: d.3, data: &d.0 }, times[i])
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
        prev = d.0;
    }
    let tr = tracker.finish(pivot).map_err(CliError::Input)?;
    match tr.frame_clock(&repeated) {
        Ok(c) => eprintln!("frame clock: {}", c.describe()),
        Err(e) => eprintln!("frame clock: {e}"),
    }
    let low = tr.doubtful_frames();
    let (px, py) = tr.pivot_px;
    let how = match &tr.circle {
        Some(c) => format!("fitted to the clean track (radius {:.2} px, scatter {:.2} px RMS)", c.radius, c.rms),
        None => format!("given (median radius {:.2} px)", tr.radius_px),
    };
    let shaken = tr.camera_shift_px.iter().filter(|&&s| s != (0, 0)).count();
    if shaken > 0 {
        eprintln!("camera shake undone in {shaken} frames (up to {:.1} px)", tr.max_camera_shift_px());
    }
    eprintln!(
        "tracked {} frames ({w} × {h} px, template disc {t} px across): {} lost, {low} doubtful (quality below {doubt}); pivot ({px:.2}, {py:.2}) px {how}",
        tr.points.len(),
        tr.lost_frames(),
        t = tr.template_px,
        doubt = pendulum::track::DOUBTFUL_BELOW
    );
    write_out(&a.output, &tr.to_csv())
}

fn render_frames(a: &RenderFramesArgs) -> Result<(), CliError> {
    use pendulum::track::render::{Render, Scene};
    if !(a.seconds > 0.0 && a.seconds <= 3600.0) {
        return Err(CliError::Input(format!("invalid --seconds: got {}, expected 0 < s ≤ 3600", a.seconds)));
    }
    let sc = Scene { noise_grey: a.noise, flicker: a.flicker, tilt_deg: a.tilt, ..Scene::new(a.width, a.height, a.fps, a.seconds, a.seed) };
    let r = Render::new(&sc).map_err(CliError::Input)?;
    std::fs::create_dir_all(&a.out_dir).map_err(|e| CliError::Input(format!("cannot create {}: {e}", a.out_dir.display())))?;
    let mut buf = Vec::new();
    let mut times = String::new();
    for i in 0..r.frames() {
        r.frame(i, &mut buf);
        let p = a.out_dir.join(format!("frame_{i:05}.png"));
        image::save_buffer(&p, &buf, a.width as u32, a.height as u32, image::ColorType::L8)
            .map_err(|e| CliError::Run(format!("cannot write {}: {e}", p.display())))?;
        times.push_str(&format!("{}\n", r.times_s[i]));
    }
    write_out(&Some(a.out_dir.join("times.txt")), &times)?;
    write_out(&Some(a.out_dir.join("truth.csv")), &r.truth_csv())?;
    eprintln!(
        "wrote {} frames ({} × {} px, {} fps) to {}, with times.txt and truth.csv; the bob starts at ({:.0}, {:.0}) px, the pivot is at ({:.1}, {:.1}) px",
        r.frames(),
        a.width,
        a.height,
        a.fps,
        a.out_dir.display(),
        r.bob_px[0].0,
        r.bob_px[0].1,
        sc.pivot_px.0,
        sc.pivot_px.1
    );
    Ok(())
}
