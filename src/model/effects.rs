//! Unmodelled effects: physics the paper leaves out, as composable additions to any model.
//!
//! Each has a name used everywhere (CLI, JSON, the page, the diagnosis) and a physical unit:
//!
//! | name                | adds                                                  | unit      |
//! |---------------------|-------------------------------------------------------|-----------|
//! | `viscous_damping`   | torque −β·φ̇                                          | N·m·s/rad |
//! | `coulomb_friction`  | pivot friction torque −τ_f·sign φ̇, with true stick–slip (static = kinetic) | N·m |
//! | `hinge_stiffness`   | restoring torque −k_h·φ (e.g. the adhesive-tape hinge) | N·m/rad   |
//! | `added_inertia`     | extra moment of inertia ΔJ (theory: ρπB²L³/12)        | kg·m²     |
//! | `angle_offset`      | the sensor's zero: recorded φ = φ + δ                  | deg (CLI), rad inside |
//! | `time_scale`        | clock / frame-rate error: recorded t = s·t            | 1         |
//! | `pivot_offset`      | pivot a distance d below the plate's top edge         | m         |
//! | `background_draft`  | a steady draft added to V0                            | m/s       |
//!
//! The first five change the dynamics; `angle_offset` and `time_scale` change only how the motion
//! is recorded, and are applied when a trajectory is sampled.

use serde::{Deserialize, Serialize};

use super::spec::{ParamError, check_range};

/// The names of all effects, in a fixed order.
pub const EFFECT_NAMES: [&str; 8] =
    ["viscous_damping", "coulomb_friction", "hinge_stiffness", "added_inertia", "angle_offset", "time_scale", "pivot_offset", "background_draft"];

/// Added inertia of a flat plate moving normal to itself: ρπ(B/2)² per unit length, integrated
/// over ξ² from 0 to L: ΔJ = ρπB²L³/12 [kg·m²].
pub fn theoretical_added_inertia(density_kg_m3: f64, width_m: f64, length_m: f64) -> f64 {
    density_kg_m3 * std::f64::consts::PI * width_m * width_m * length_m.powi(3) / 12.0
}

/// The set of unmodelled effects; zero (or 1 for `time_scale`) means absent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Effects {
    /// β, N·m·s/rad.
    pub viscous_damping_nms: f64,
    /// τ_f, N·m.
    pub coulomb_friction_nm: f64,
    /// k_h, N·m/rad.
    pub hinge_stiffness_nm_per_rad: f64,
    /// ΔJ, kg·m².
    pub added_inertia_kgm2: f64,
    /// δ, rad.
    pub angle_offset_rad: f64,
    /// s (recorded time = s × true time).
    pub time_scale: f64,
    /// d, m (0: pivot at the top edge).
    pub pivot_offset_m: f64,
    /// Steady extra flow, m/s.
    pub background_draft_m_s: f64,
}

impl Default for Effects {
    fn default() -> Self {
        Effects {
            viscous_damping_nms: 0.0,
            coulomb_friction_nm: 0.0,
            hinge_stiffness_nm_per_rad: 0.0,
            added_inertia_kgm2: 0.0,
            angle_offset_rad: 0.0,
            time_scale: 1.0,
            pivot_offset_m: 0.0,
            background_draft_m_s: 0.0,
        }
    }
}

impl Effects {
    /// The field of effect `name`, in SI units (`angle_offset` in rad); `None` for an unknown name.
    /// The one place that maps names to fields; no range check (fitters keep their own bounds).
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "viscous_damping" => &mut self.viscous_damping_nms,
            "coulomb_friction" => &mut self.coulomb_friction_nm,
            "hinge_stiffness" => &mut self.hinge_stiffness_nm_per_rad,
            "added_inertia" => &mut self.added_inertia_kgm2,
            "angle_offset" => &mut self.angle_offset_rad,
            "time_scale" => &mut self.time_scale,
            "pivot_offset" => &mut self.pivot_offset_m,
            "background_draft" => &mut self.background_draft_m_s,
            _ => return None,
        })
    }

    /// Value of effect `name` in SI units (`angle_offset` in rad).
    pub fn si(&self, name: &str) -> Option<f64> {
        let mut copy = *self;
        copy.field_mut(name).map(|v| *v)
    }

    /// Value of effect `name` in its public unit (see the table above; `angle_offset` in degrees).
    pub fn get(&self, name: &str) -> Option<f64> {
        let v = self.si(name)?;
        Some(if name == "angle_offset" { v.to_degrees() } else { v })
    }

    /// Set effect `name` to `value` in its public unit, checking the range.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let p = format!("--effect {name}");
        match name {
            "viscous_damping" => self.viscous_damping_nms = check_range(&p, value, 0.0, true, 1e3, true, "N·m·s/rad")?,
            "coulomb_friction" => self.coulomb_friction_nm = check_range(&p, value, 0.0, true, 1e3, true, "N·m")?,
            "hinge_stiffness" => self.hinge_stiffness_nm_per_rad = check_range(&p, value, -1e4, true, 1e4, true, "N·m/rad")?,
            "added_inertia" => self.added_inertia_kgm2 = check_range(&p, value, -1e3, true, 1e3, true, "kg·m²")?,
            "angle_offset" => self.angle_offset_rad = check_range(&p, value, -90.0, true, 90.0, true, "deg")?.to_radians(),
            "time_scale" => self.time_scale = check_range(&p, value, 0.5, true, 2.0, true, "")?,
            "pivot_offset" => self.pivot_offset_m = check_range(&p, value, 0.0, true, 1e3, true, "m")?,
            "background_draft" => self.background_draft_m_s = check_range(&p, value, -500.0, true, 500.0, true, "m/s")?,
            other => {
                return Err(ParamError::new("--effect", format!("unknown effect '{other}'"), format!("one of {}", EFFECT_NAMES.join(", "))));
            }
        }
        Ok(())
    }

    /// Parse `name=value` (as given to `--effect`). `added_inertia=theory` takes the flat-plate value
    /// for the given geometry.
    pub fn apply_spec(&mut self, text: &str, density_kg_m3: f64, width_m: f64, length_m: f64) -> Result<(), ParamError> {
        let Some((name, value)) = text.split_once('=') else {
            return Err(ParamError::new("--effect", format!("'{text}'"), format!("name=value with name one of {}", EFFECT_NAMES.join(", "))));
        };
        let name = name.trim();
        let value = value.trim();
        let v = if name == "added_inertia" && value.eq_ignore_ascii_case("theory") {
            theoretical_added_inertia(density_kg_m3, width_m, length_m)
        } else {
            value.parse::<f64>().map_err(|_| ParamError::new(format!("--effect {name}"), format!("'{value}'"), "a number"))?
        };
        self.set(name, v)
    }

    /// The active effects as `name=value` strings (CLI form).
    pub fn to_specs(&self) -> Vec<String> {
        let none = Effects::default();
        EFFECT_NAMES.iter().filter(|n| self.get(n) != none.get(n)).map(|n| format!("{n}={}", self.get(n).unwrap_or(0.0))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_get_and_specs() {
        let mut e = Effects::default();
        e.apply_spec("viscous_damping=1e-4", 1.2, 0.1, 0.4185).unwrap();
        e.apply_spec("angle_offset=2", 1.2, 0.1, 0.4185).unwrap();
        e.apply_spec("added_inertia=theory", 1.2, 0.1, 0.4185).unwrap();
        assert!((e.angle_offset_rad - 2f64.to_radians()).abs() < 1e-15);
        let ja = theoretical_added_inertia(1.2, 0.1, 0.4185);
        assert!((e.added_inertia_kgm2 - ja).abs() < 1e-18);
        // J_a / J = πρBL/(4m) for the paper's plate: 7.9 % (notes: ≈ 8 % for a 1 mm plate).
        let j = 0.0498 * 0.4185f64.powi(2) / 3.0;
        assert!((ja / j - 0.0792).abs() < 0.0005, "{}", ja / j);
        let specs = e.to_specs();
        assert_eq!(specs.len(), 3);
        let mut f = Effects::default();
        for s in &specs {
            f.apply_spec(s, 1.2, 0.1, 0.4185).unwrap();
        }
        assert!((f.angle_offset_rad - e.angle_offset_rad).abs() < 1e-15);
        assert!(e.apply_spec("magic=1", 1.2, 0.1, 0.4).unwrap_err().to_string().contains("unknown effect 'magic'"));
        assert!(e.apply_spec("time_scale=7", 1.2, 0.1, 0.4).unwrap_err().to_string().contains("time_scale"));
        assert!(e.apply_spec("viscous_damping", 1.2, 0.1, 0.4).is_err());
    }
}
