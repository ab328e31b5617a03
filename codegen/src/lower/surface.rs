//! What a sliding surface adds beyond `s = ė + c e` (docs/model.md §3.1):
//! integral action `s = ė + c e + c_i I` with `İ = e`, bounded and with
//! anti-windup, and the input filter, a first-order low-pass of the
//! surface's inputs e and ė, so sensor noise reaches neither s nor the
//! equivalent control at full bandwidth.
//!
//! Both are memory, so they are declared before the step ([`declare`]), used
//! by the position and attitude laws ([`SurfaceState::inputs`],
//! [`SurfaceState::value`], [`SurfaceState::switching`]) and, for the
//! integral, advanced after saturation ([`SurfaceState::advance`]), when the
//! step knows what it commanded.
use fsmc_dsl::model::SwitchingLaw;
use fsmc_runtime::Channel;

use super::builder::{Lw, V, ZERO};
use super::LowerError;
use crate::ir::*;

/// The memory of the six surfaces, in [`Channel`] order.
pub struct SurfaceState {
    /// I = ∫e of the surfaces with integral action.
    integral: [Option<SlotId>; 6],
    /// Filtered e and ė of the surfaces with an input filter.
    filtered: [Option<[SlotId; 2]>; 6],
    /// e of this step, per channel, for [`SurfaceState::advance`].
    error: [V; 6],
    /// True when σ is inside its boundary layer (integration allowed).
    inside: [Option<V>; 6],
    /// exp(−ω dt) per distinct ω, computed once per step.
    decay: Vec<(u64, V)>,
    /// s of the last good step and the low-passed ṡ of the surfaces whose
    /// rule base reads ṡ (docs/model.md §3.7).
    rate: [Option<[SlotId; 2]>; 6],
    /// exp(−ω dt) per distinct ṡ-filter ω.
    rate_decay: Vec<(u64, V)>,
}

pub fn declare(lw: &mut Lw) -> SurfaceState {
    let mut integral = [None; 6];
    let mut filtered = [None; 6];
    let mut rate = [None; 6];
    for c in Channel::ALL {
        let n = c.name();
        let surf = lw.m.surface(c);
        let unit = if c.is_position() { "m s" } else { "rad s" };
        if surf.integral.is_some() {
            integral[c as usize] = Some(lw.declare(
                &format!("integral_{n}"),
                0.0,
                &format!("Integral of the {n} error ∫e [{unit}] (docs/model.md §3.1)."),
            ));
        }
        if surf.input_filter.is_some() {
            let du = if c.is_position() { "m/s" } else { "rad/s" };
            let e = lw.declare(
                &format!("e_{n}_filtered"),
                0.0,
                &format!(
                    "Input filter: the low-passed {n} error [{}] (docs/model.md §3.1).",
                    &unit[..unit.len() - 2]
                ),
            );
            let ed = lw.declare(
                &format!("e_{n}_dot_filtered"),
                0.0,
                &format!(
                    "Input filter: the low-passed {n} error rate [{du}] (docs/model.md §3.1)."
                ),
            );
            filtered[c as usize] = Some([e, ed]);
        }
        if let SwitchingLaw::Fuzzy { rate: Some(_), .. } = surf.law {
            let (su, au) = if c.is_position() {
                ("m/s", "m/s²")
            } else {
                ("rad/s", "rad/s²")
            };
            let last = lw.declare(
                &format!("s_{n}_last"),
                0.0,
                &format!(
                    "The {n} surface of the last good step [{su}], for ṡ (docs/model.md §3.7)."
                ),
            );
            let sdot = lw.declare(
                &format!("s_{n}_rate"),
                0.0,
                &format!("ṡ_f of the {n} surface [{au}]: the low-passed difference of s (docs/model.md §3.7)."),
            );
            rate[c as usize] = Some([last, sdot]);
        }
    }
    SurfaceState {
        integral,
        filtered,
        error: [ZERO; 6],
        inside: [None; 6],
        decay: Vec::new(),
        rate,
        rate_decay: Vec::new(),
    }
}

impl SurfaceState {
    /// s = ė + c e (+ c_i I₀ with the integral at the start of the step).
    pub fn value(&mut self, lw: &mut Lw, c: Channel, e: V, edot: V) -> V {
        self.error[c as usize] = e;
        let slope = lw.slope(c);
        let ce = lw.mul(slope, e);
        let s = lw.add(edot, ce);
        let s = match (self.integral[c as usize], lw.m.surface(c).integral) {
            (Some(slot), Some(_)) => {
                let ci = integral_gain(lw, c);
                let i0 = lw.prev(slot);
                let x = lw.mul(ci, i0);
                lw.add(s, x)
            }
            _ => s,
        };
        lw.name(s, &format!("s_{}", c.name()))
    }

    /// The integral's share of the equivalent control's ṡ: `c_i e` (the law
    /// subtracts it where it subtracts `c ė`), or `None`.
    pub fn feedforward(&self, lw: &mut Lw, c: Channel) -> Option<V> {
        lw.m.surface(c).integral?;
        let ci = integral_gain(lw, c);
        let x = lw.mul(ci, self.error[c as usize]);
        Some(lw.name(x, &format!("ci_e_{}", c.name())))
    }

    /// The surface inputs as the law uses them: e and ė, or with an input
    /// filter `x_f1 = x + (x_f0 − x) exp(−ω dt)` of each (the error of a
    /// wrapped channel is filtered as `e + wrap(e_f0 − e) E`, so it never
    /// averages across ±π). Starts at the first good step's inputs.
    pub fn inputs(
        &mut self,
        lw: &mut Lw,
        c: Channel,
        (e, edot): (V, V),
        wrap: bool,
        dt: V,
        started: V,
    ) -> (V, V) {
        let (Some(slots), Some(omega)) = (self.filtered[c as usize], lw.m.surface(c).input_filter)
        else {
            return (e, edot);
        };
        let n = c.name();
        lw.block(&format!(
            "Input filter of the {n} surface: x_f1 = x + (x_f0 − x) exp(−ω dt) for e and ė, docs/model.md §3.1"
        ));
        let decay = self.decay(lw, c, omega, dt);
        let e = lw.low_pass(
            slots[0],
            e,
            decay,
            started,
            wrap,
            &format!("e_{n}_filtered"),
        );
        let edot = lw.low_pass(
            slots[1],
            edot,
            decay,
            started,
            false,
            &format!("e_{n}_dot_filtered"),
        );
        (e, edot)
    }

    /// σ of the surface value; also notes whether it lies inside the
    /// boundary layer, where the integral may run. A two-input rule base
    /// also reads ṡ_f ([`SurfaceState::rate`]).
    pub fn switching(
        &mut self,
        lw: &mut Lw,
        c: Channel,
        s: V,
        dt: V,
        started: V,
    ) -> Result<V, LowerError> {
        let surf = lw.m.surface(c);
        if surf.integral.is_some() {
            self.inside[c as usize] = inside_boundary_layer(lw, c, s);
        }
        let sdot = self.rate(lw, c, s, dt, started);
        let m = lw.m;
        lw.switching(m.surface(c), s, sdot)
    }

    /// The ṡ estimate of docs/model.md §3.7: the difference of s over the
    /// step, `(s − s_last)/dt` (0 before the first good step), low-passed,
    /// `ṡ_f1 = d + (ṡ_f0 − d)·exp(−ω dt)` (the exact step of `ṡ_f' = ω (d −
    /// ṡ_f)` with d held). Both slots are stored only on good steps, as all
    /// memory. `None` when the surface's rule base has one input.
    fn rate(&mut self, lw: &mut Lw, c: Channel, s: V, dt: V, started: V) -> Option<V> {
        let [last, slot] = self.rate[c as usize]?;
        let SwitchingLaw::Fuzzy { rate: Some(r), .. } = lw.m.surface(c).law else {
            return None;
        };
        let n = c.name();
        lw.block(&format!(
            "ṡ of the {n} surface for its two-input rule base: d = (s − s_last)/dt, ṡ_f1 = d + (ṡ_f0 − d) exp(−ω dt), docs/model.md §3.7"
        ));
        let prev = lw.prev(last);
        let ds = lw.sub(s, prev);
        let d = lw.div(ds, dt);
        let d = lw.select(started, d, ZERO);
        let d = lw.name(d, &format!("s_{n}_difference"));
        let decay = match self
            .rate_decay
            .iter()
            .find(|(w, _)| *w == r.filter.to_bits())
        {
            Some(&(_, e)) => e,
            None => {
                let e = lw.decay(
                    &format!("NEG_RATE_FILTER_OMEGA_{}", n.to_uppercase()),
                    r.filter,
                    "−ω of the ṡ estimate's low-pass [rad/s] (`rate_filter`).",
                    dt,
                    &format!("rate_filter_decay_{n}"),
                );
                self.rate_decay.push((r.filter.to_bits(), e));
                e
            }
        };
        lw.remember(last, s);
        Some(lw.low_pass(slot, d, decay, started, false, &format!("s_{n}_dot")))
    }

    fn decay(&mut self, lw: &mut Lw, c: Channel, omega: f64, dt: V) -> V {
        if let Some(&(_, e)) = self.decay.iter().find(|(w, _)| *w == omega.to_bits()) {
            return e;
        }
        let e = lw.decay(
            &format!("NEG_INPUT_FILTER_OMEGA_{}", c.name().to_uppercase()),
            omega,
            "−ω of the surface's input filter [rad/s].",
            dt,
            &format!("input_filter_decay_{}", c.name()),
        );
        self.decay.push((omega.to_bits(), e));
        e
    }

    /// I₁ = clamp(I₀ + e dt, ±limit/c_i) while σ is inside its boundary
    /// layer and the channel's command was not clipped in the direction the
    /// integral pushes; else I₀ (conditional integration, docs/model.md
    /// §3.1). `clipped[c]` = (raw command, command sent) of an attitude
    /// channel's actuator; position channels have none (their command is a
    /// force the allocation splits).
    pub fn advance(&self, lw: &mut Lw, dt: V, clipped: &[Option<(V, V)>; 6]) {
        for c in Channel::ALL {
            let (Some(slot), Some(int)) = (self.integral[c as usize], lw.m.surface(c).integral)
            else {
                continue;
            };
            let n = c.name();
            let up = n.to_uppercase();
            lw.block(&format!(
                "Integral of the {n} error, bounded, held while σ is outside its boundary layer or the command is clipped the way it pushes (docs/model.md §3.1)"
            ));
            let e = self.error[c as usize];
            let i0 = lw.prev(slot);
            let x = lw.mul(e, dt);
            let x = lw.add(i0, x);
            let bound = int.limit / int.gain;
            let lo = lw.k(
                &format!("INTEGRAL_MIN_{up}"),
                -bound,
                "−limit/c_i: the bound on ∫e.",
            );
            let hi = lw.k(
                &format!("INTEGRAL_MAX_{up}"),
                bound,
                "limit/c_i: the bound on ∫e.",
            );
            let i1 = lw.clamp(x, lo, hi);
            let mut run = self.inside[c as usize];
            if let Some((raw, sent)) = clipped[c as usize] {
                // Growing I moves the command by −k σ'(s) c_i e dt: windup when
                // that is the direction the command was clipped in,
                // sign(−k e) = sign(raw − sent).
                let d = lw.sub(raw, sent);
                let ed = lw.mul(e, d);
                let k = lw.m.surface(c).gain;
                // Free to integrate when not: k > 0 winds up on e·d < 0, k < 0 on
                // e·d > 0 (written as the complement, which also keeps a NaN
                // frozen; such a step holds anyway).
                let free = if k > 0.0 {
                    lw.bin(BinOp::Ge, ed, ZERO)
                } else {
                    lw.bin(BinOp::Le, ed, ZERO)
                };
                run = Some(match run {
                    Some(r) => lw.and(r, free),
                    None => free,
                });
            }
            let i1 = match run {
                Some(r) => lw.select(r, i1, i0),
                None => i1,
            };
            let i1 = lw.name(i1, &format!("integral_{n}_next"));
            lw.remember(slot, i1);
        }
    }
}

/// c_i [1/s²].
fn integral_gain(lw: &mut Lw, c: Channel) -> V {
    let ci = lw.m.surface(c).integral.map_or(0.0, |i| i.gain);
    lw.k(
        &format!("INTEGRAL_GAIN_{}", c.name().to_uppercase()),
        ci,
        "Integral gain c_i of s = ė + c e + c_i ∫e [1/s²].",
    )
}

/// |s| inside the switching law's boundary layer: |s/Φ| < 1 (sat), |s/ε| < 1
/// (tanh), s/s_max strictly inside the fuzzy input universe; `sign` has no
/// layer (`None`: always).
fn inside_boundary_layer(lw: &mut Lw, c: Channel, s: V) -> Option<V> {
    let up = c.name().to_uppercase();
    let (width, lo, hi) = match &lw.m.surface(c).law {
        SwitchingLaw::Sign => return None,
        SwitchingLaw::Sat { width } => (*width, -1.0, 1.0),
        SwitchingLaw::Tanh { eps } => (*eps, -1.0, 1.0),
        SwitchingLaw::Fuzzy {
            rule_base, scale, ..
        } => (*scale, rule_base.input.range.min, rule_base.input.range.max),
    };
    let lo = lw.k(
        &format!("BOUNDARY_LAYER_MIN_{up}"),
        lo * width,
        "Lower edge of the boundary layer, in units of s.",
    );
    let hi = lw.k(
        &format!("BOUNDARY_LAYER_MAX_{up}"),
        hi * width,
        "Upper edge of the boundary layer, in units of s.",
    );
    let a = lw.bin(BinOp::Lt, lo, s);
    let b = lw.bin(BinOp::Lt, s, hi);
    let x = lw.and(a, b);
    Some(lw.name(x, &format!("inside_layer_{}", c.name())))
}
