//! {{description}}: the physics, free of FMI.
//!
//! Written by `cargo xtask new-unit` as a first-order lag, `τ·dy/dt = u − y`, stepped exactly
//! over each step with its input held (`y ← u + (y − u)·e^(−h/τ)`): replace it with your
//! unit's physics, keeping parameters in one struct and the state in the model's type.

use serde::{Deserialize, Serialize};

/// The unit's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct {{Name}}Params {
    /// Time constant τ [s].
    pub time_constant: f64,
}

impl Default for {{Name}}Params {
    fn default() -> Self {
        {{Name}}Params { time_constant: 1.0 }
    }
}

/// The unit's state: its output y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct {{Name}} {
    params: {{Name}}Params,
    y: f64,
}

impl {{Name}} {
    /// The unit from `params`, starting at `y0`; an error naming a parameter it cannot take.
    pub fn new(params: {{Name}}Params, y0: f64) -> Result<Self, String> {
        if !(params.time_constant > 0.0 && params.time_constant.is_finite()) {
            return Err(format!(
                "time_constant = {} s: it must be a positive number of seconds",
                params.time_constant
            ));
        }
        Ok({{Name}} { params, y: y0 })
    }

    /// The output y.
    pub fn output(&self) -> f64 {
        self.y
    }

    /// Advances by `h` [s] with the input `u` held.
    pub fn step(&mut self, u: f64, h: f64) {
        let decay = (-h / self.params.time_constant).exp();
        self.y = u + (self.y - u) * decay;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_step_reaches_one_minus_one_over_e_in_one_time_constant() {
        let mut m = {{Name}}::new({{Name}}Params { time_constant: 2.0 }, 0.0).unwrap();
        for _ in 0..200 {
            m.step(1.0, 0.01);
        }
        assert_relative_eq!(m.output(), 1.0 - (-1.0f64).exp(), max_relative = 1e-12);
    }

    #[test]
    fn a_time_constant_that_is_not_positive_is_refused() {
        let e = {{Name}}::new({{Name}}Params { time_constant: 0.0 }, 0.0).unwrap_err();
        assert!(e.contains("time_constant"), "{e}");
    }
}
