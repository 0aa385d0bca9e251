//! Control of the generator and of the plate area (the seed's third task, and its "area control
//! action in case of perforated pendulum").
//!
//! A control law picks, from the sign of a switching signal s(t, φ, φ̇), one of two settings:
//! generator coefficient b [N·m·s/rad] and plate-area factor (the fraction of B that meets the flow,
//! 1 for a solid plate). Constant control is the seed's eq. (5) with a fixed b.
//!
//! | signal       | s                         | typical use                                        |
//! |--------------|---------------------------|----------------------------------------------------|
//! | `omega`      | φ̇                         | harvest on one stroke only                         |
//! | `phi_omega`  | φ·φ̇                       | brake while swinging out, free on the way back     |
//! | `omega_vn`   | φ̇·V_n(tip)                | act only while the plate moves with the relative flow |
//!
//! The switch is located exactly by the integrator (it is a switching function of the model), so a
//! switched generator costs no accuracy. Area control changes only the fluid torque: the plate's mass
//! and inertia stay (a perforated plate whose holes open and close).

use serde::{Deserialize, Serialize};

use super::spec::{ParamError, Spec};

/// The signal whose sign selects the control setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    /// No switching: always the "on" setting.
    Constant,
    /// s = φ̇.
    Omega,
    /// s = φ·φ̇.
    PhiOmega,
    /// s = φ̇·V_n at the tip.
    OmegaVn,
}

/// A control law. `b_on`/`area_on` apply while s > 0, `b_off`/`area_off` while s < 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Control {
    /// Switching signal.
    pub signal: Signal,
    /// Generator coefficient while s > 0, N·m·s/rad; `None`: the model's `damper_nms_per_rad`.
    pub b_on: Option<f64>,
    /// Generator coefficient while s < 0, N·m·s/rad; `None`: the same as while s > 0.
    pub b_off: Option<f64>,
    /// Plate-area factor while s > 0 (fraction of B, 0..1].
    pub area_on: f64,
    /// Plate-area factor while s < 0.
    pub area_off: f64,
}

impl Default for Control {
    fn default() -> Self {
        Control { signal: Signal::Constant, b_on: None, b_off: None, area_on: 1.0, area_off: 1.0 }
    }
}

impl Control {
    /// True when the law never switches.
    pub fn is_constant(&self) -> bool {
        self.signal == Signal::Constant
    }

    /// Parse `constant`, or `omega|phi_omega|omega_vn[:b_on=…,b_off=…,area_on=…,area_off=…]`,
    /// or `perforated:area_off=0.5[,signal=omega]` (area control with the generator unchanged).
    pub fn parse(text: &str) -> Result<Control, ParamError> {
        let mut s = Spec::parse("--control", text)?;
        let keys = ["b_on", "b_off", "area_on", "area_off"];
        let mut c = Control::default();
        let kind = s.kind.clone();
        match kind.as_str() {
            "constant" | "none" => {
                s.finish(&[])?;
                return Ok(c);
            }
            "omega" | "one_stroke" => c.signal = Signal::Omega,
            "phi_omega" => c.signal = Signal::PhiOmega,
            "omega_vn" => c.signal = Signal::OmegaVn,
            "perforated" => {
                c.signal = match s.raw("signal").as_deref() {
                    None | Some("omega") => Signal::Omega,
                    Some("phi_omega") => Signal::PhiOmega,
                    Some("omega_vn") => Signal::OmegaVn,
                    Some(o) => return Err(ParamError::new("--control perforated: signal", format!("'{o}'"), "omega, phi_omega or omega_vn")),
                };
                c.area_off = s.num("area_off", Some(0.5), 0.0, 1.0, "(fraction of B)")?;
                c.area_on = s.num("area_on", Some(1.0), 0.0, 1.0, "(fraction of B)")?;
                s.finish(&["signal", "area_on", "area_off"])?;
                return Ok(c);
            }
            other => {
                return Err(ParamError::new("--control", format!("unknown control law '{other}'"), "one of constant, omega, phi_omega, omega_vn, perforated"));
            }
        }
        c.b_on = match s.raw("b_on") {
            Some(v) => Some(
                v.parse()
                    .ok()
                    .filter(|x: &f64| x.is_finite() && *x >= 0.0 && *x <= 1e3)
                    .ok_or_else(|| ParamError::new("--control: b_on", format!("'{v}'"), "a number in [0, 1000] N·m·s/rad"))?,
            ),
            None => None,
        };
        c.b_off = Some(s.num("b_off", Some(0.0), 0.0, 1e3, "N·m·s/rad")?);
        c.area_on = s.num("area_on", Some(1.0), 0.0, 1.0, "(fraction of B)")?;
        c.area_off = s.num("area_off", Some(1.0), 0.0, 1.0, "(fraction of B)")?;
        s.finish(&keys)?;
        Ok(c)
    }

    /// (b while s > 0, b while s < 0) for a model whose constant generator coefficient is `b`.
    pub fn generator(&self, b: f64) -> (f64, f64) {
        let on = self.b_on.unwrap_or(b);
        let off = if self.is_constant() { on } else { self.b_off.unwrap_or(on) };
        (on, off)
    }

    /// (area factor while s > 0, while s < 0).
    pub fn area(&self) -> (f64, f64) {
        if self.is_constant() { (self.area_on, self.area_on) } else { (self.area_on, self.area_off) }
    }

    /// The command-line form (inverse of [`Control::parse`]).
    pub fn to_spec(&self) -> String {
        let sig = match self.signal {
            Signal::Constant => return "constant".into(),
            Signal::Omega => "omega",
            Signal::PhiOmega => "phi_omega",
            Signal::OmegaVn => "omega_vn",
        };
        let Some(b_off) = self.b_off else {
            return format!("perforated:signal={sig},area_on={},area_off={}", self.area_on, self.area_off);
        };
        let mut s = format!("{sig}:b_off={b_off},area_on={},area_off={}", self.area_on, self.area_off);
        if let Some(b) = self.b_on {
            s.push_str(&format!(",b_on={b}"));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_forms() {
        assert!(Control::parse("constant").unwrap().is_constant());
        let c = Control::parse("omega:b_off=0").unwrap();
        assert_eq!(c.signal, Signal::Omega);
        assert_eq!(c.generator(0.02), (0.02, 0.0));
        let p = Control::parse("perforated:area_off=0.4").unwrap();
        assert_eq!(p.generator(0.02), (0.02, 0.02));
        assert_eq!((p.area_on, p.area_off), (1.0, 0.4));
        for t in ["omega:b_off=0.001,area_off=0.5,b_on=0.03", "phi_omega:b_off=0", "perforated:signal=omega_vn,area_on=1,area_off=0.3"] {
            let c = Control::parse(t).unwrap();
            let d = Control::parse(&c.to_spec()).unwrap();
            assert_eq!(c.to_spec(), d.to_spec());
        }
        assert!(Control::parse("bang_bang").unwrap_err().to_string().contains("unknown control law"));
        assert!(Control::parse("omega:area_off=2").unwrap_err().to_string().contains("area_off"));
    }
}
