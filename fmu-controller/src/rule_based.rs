//! The paper's rule-based power management, row by row: normal mode (A), charging mode (B),
//! braking mode (C), and the charge flag with hysteresis between SOC_min and SOC_max.

use serde::{Deserialize, Serialize};

/// The rules' own thresholds [W] and SOC window [1]. The engine's and the motor's ratings
/// (the paper's P_e,max, P_m,max and P_m,min) are the plant's, not thresholds: the split takes
/// them from the controller's model of the plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    /// "Engine on" power line P_e_on.
    pub p_e_on: f64,
    /// "Motor assist" power line P_m_a.
    pub p_m_a: f64,
    /// Recharge power P_ch.
    pub p_ch: f64,
    pub soc_min: f64,
    pub soc_max: f64,
}

impl Default for Thresholds {
    /// P_e_on and P_m_a derived from the V6's BSFC map ([`crate::thresholds`]); P_ch chosen;
    /// the paper's 55–60 % SOC window.
    fn default() -> Self {
        Thresholds {
            p_e_on: 22_400.0,
            p_m_a: 104_400.0,
            p_ch: 10_000.0,
            soc_min: 0.55,
            soc_max: 0.60,
        }
    }
}

/// The power manager's mode, as reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Mode {
    #[default]
    Normal = 1,
    Charging = 2,
    Braking = 3,
    Conventional = 4,
}

/// Which row of the paper's rule table decided the split (A1 = 11 … C2 = 32; 0 = coasting,
/// no power asked).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Row {
    #[default]
    Coast = 0,
    A1 = 11,
    A2 = 12,
    A3 = 13,
    A4 = 14,
    B1 = 21,
    B2 = 22,
    B3 = 23,
    C1 = 31,
    C2 = 32,
}

/// Engine, motor and friction-brake power commands [W] (brake ≤ 0).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Split {
    /// The request P_req.
    pub p_req: f64,
    /// P_req plus P_ch when charging.
    pub p_tot: f64,
    pub p_e: f64,
    pub p_m: f64,
    pub p_b: f64,
    pub mode: Mode,
    pub row: Row,
}

/// The charge flag: set below SOC_min, cleared above SOC_max, kept in between.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ChargeFlag(pub bool);

impl ChargeFlag {
    /// Applies the hysteresis for the present SOC and returns the flag.
    pub fn update(&mut self, soc: f64, t: &Thresholds) -> bool {
        if soc < t.soc_min {
            self.0 = true;
        } else if soc > t.soc_max {
            self.0 = false;
        }
        self.0
    }
}

/// The paper's split of the power request `p_req` [W]. `p_e_max` is the engine's rating;
/// `p_m_max` and `p_m_min` are the motor's limits now (its envelope and the battery's), already
/// intersected with its rating.
pub fn split(
    p_req: f64,
    charging: bool,
    t: &Thresholds,
    p_e_max: f64,
    p_m_max: f64,
    p_m_min: f64,
) -> Split {
    let p_tot = if charging { p_req + t.p_ch } else { p_req };
    let s = |p_e: f64, p_m: f64, p_b: f64, mode: Mode, row: Row| Split {
        p_req,
        p_tot,
        p_e,
        p_m,
        p_b,
        mode,
        row,
    };
    if p_req < 0.0 {
        return if p_req >= p_m_min {
            s(0.0, p_req, 0.0, Mode::Braking, Row::C1)
        } else {
            s(0.0, p_m_min, p_req - p_m_min, Mode::Braking, Row::C2)
        };
    }
    if p_req == 0.0 {
        return s(
            0.0,
            0.0,
            0.0,
            if charging {
                Mode::Charging
            } else {
                Mode::Normal
            },
            Row::Coast,
        );
    }
    if !charging {
        if p_tot <= t.p_e_on {
            s(0.0, p_tot, 0.0, Mode::Normal, Row::A1)
        } else if p_tot <= t.p_m_a {
            s(p_tot, 0.0, 0.0, Mode::Normal, Row::A2)
        } else if p_tot <= t.p_m_a + p_m_max {
            s(t.p_m_a, p_tot - t.p_m_a, 0.0, Mode::Normal, Row::A3)
        } else {
            s(p_tot - p_m_max, p_m_max, 0.0, Mode::Normal, Row::A4)
        }
    } else if p_tot <= t.p_e_on {
        s(0.0, p_req, 0.0, Mode::Charging, Row::B1)
    } else if p_tot <= p_e_max {
        s(p_tot, -t.p_ch, 0.0, Mode::Charging, Row::B2)
    } else {
        s(p_e_max, p_req - p_e_max, 0.0, Mode::Charging, Row::B3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t() -> Thresholds {
        Thresholds {
            p_e_on: 20e3,
            p_m_a: 80e3,
            p_ch: 10e3,
            soc_min: 0.55,
            soc_max: 0.6,
        }
    }

    /// The ratings the table is tried with: P_e,max, P_m,max, P_m,min [W].
    const P_E_MAX: f64 = 110e3;
    const P_M_MAX: f64 = 40e3;
    const P_M_MIN: f64 = -30e3;

    #[test]
    fn every_row_of_the_table() {
        let t = t();
        let rows = [
            (15e3, false, Row::A1, 0.0, 15e3, 0.0),
            (50e3, false, Row::A2, 50e3, 0.0, 0.0),
            (100e3, false, Row::A3, 80e3, 20e3, 0.0),
            (150e3, false, Row::A4, 110e3, 40e3, 0.0),
            (5e3, true, Row::B1, 0.0, 5e3, 0.0),
            (50e3, true, Row::B2, 60e3, -10e3, 0.0),
            (130e3, true, Row::B3, 110e3, 20e3, 0.0),
            (-20e3, false, Row::C1, 0.0, -20e3, 0.0),
            (-50e3, true, Row::C2, 0.0, -30e3, -20e3),
        ];
        for (p_req, charging, row, p_e, p_m, p_b) in rows {
            let s = split(p_req, charging, &t, P_E_MAX, P_M_MAX, P_M_MIN);
            assert_eq!(
                (s.row, s.p_e, s.p_m, s.p_b),
                (row, p_e, p_m, p_b),
                "P_req {p_req}, charging {charging}"
            );
            if p_req > 0.0 {
                // Engine and motor together deliver the request; when charging, the engine's extra
                // P_ch goes into the battery through the motor.
                assert_eq!(s.p_e + s.p_m, p_req);
            }
        }
    }

    #[test]
    fn the_charge_flag_has_hysteresis() {
        let t = t();
        let mut flag = ChargeFlag(false);
        let seq = [
            (0.58, false),
            (0.549, true),
            (0.57, true),
            (0.599, true),
            (0.601, false),
            (0.56, false),
        ];
        for (soc, expected) in seq {
            assert_eq!(flag.update(soc, &t), expected, "SOC {soc}");
        }
    }
}
