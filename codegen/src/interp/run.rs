// The body of `Interpreted::run`, included once per precision (the two
// `run`s in interp/mod.rs) with `m` the precision's kernels
// (`fsmc_runtime::math` or `math32`): the literals take the precision's type
// by inference, so the f64 instance is token for token the f64-only step it
// was (a generic body, `F::` kernels, ran 2.8 % more instructions per step).
{
    let inputs = inputs(x, r, dt);
    let v = &mut self.vals;
    v[self.inputs_at..self.inputs_at + INPUTS].copy_from_slice(&inputs);
    let p = v.as_mut_ptr();
    // SAFETY: `from_program` asserted that every value index of every
    // code, list, store and command field is below `vals.len()`, and
    // `vals` never changes length afterwards.
    macro_rules! r {
        ($i:expr) => {
            unsafe { *p.add($i as usize) }
        };
    }
    macro_rules! w {
        ($d:expr, $x:expr) => {{
            let x = $x;
            unsafe { *p.add($d as usize) = x }
        }};
    }
    // The command whose fields are the values `$f`.
    macro_rules! command {
        ($f:expr) => {{
            let f = &$f;
            Command {
                thrust: r!(f[0]),
                delta_a: r!(f[1]),
                delta_e: r!(f[2]),
                delta_r: r!(f[3]),
                delta_t: r!(f[4]),
                surfaces: [r!(f[5]), r!(f[6]), r!(f[7]), r!(f[8]), r!(f[9]), r!(f[10])],
                attitude_reference: [r!(f[11]), r!(f[12]), r!(f[13])],
                held: r!(f[14]) != 0.0,
            }
        }};
    }
    let bit = |t: bool| if t { 1.0 } else { 0.0 };
    for c in &self.code {
        // `d = expr` of the slots named, so each arm reads only those.
        macro_rules! set {
            (|$d:ident $(, $x:tt)*| $e:expr) => {{
                let [$d, $($x,)* ..] = c.v;
                w!($d, $e)
            }};
        }
        match c.kind {
            Kind::Neg => set!(|d, a| -r!(a)),
            Kind::Abs => set!(|d, a| m::abs(r!(a))),
            Kind::Sqrt => set!(|d, a| m::sqrt(r!(a))),
            Kind::Sin => set!(|d, a| m::sin(r!(a))),
            Kind::Cos => set!(|d, a| m::cos(r!(a))),
            Kind::Asin => set!(|d, a| m::asin(r!(a))),
            Kind::Tanh => set!(|d, a| m::tanh(r!(a))),
            Kind::Exp => set!(|d, a| m::exp(r!(a))),
            Kind::Sign => set!(|d, a| m::sign(r!(a))),
            Kind::WrapPi => set!(|d, a| m::wrap_pi(r!(a))),
            Kind::IsFinite => set!(|d, a| bit(r!(a).is_finite())),
            Kind::Not => set!(|d, a| bit(r!(a) == 0.0)),
            Kind::Copy => set!(|d, a| r!(a)),
            Kind::Add => set!(|d, a, b| r!(a) + r!(b)),
            Kind::Sub => set!(|d, a, b| r!(a) - r!(b)),
            Kind::Mul => set!(|d, a, b| r!(a) * r!(b)),
            Kind::Div => set!(|d, a, b| r!(a) / r!(b)),
            Kind::Atan2 => set!(|d, a, b| m::atan2(r!(a), r!(b))),
            Kind::Min => set!(|d, a, b| m::min(r!(a), r!(b))),
            Kind::Max => set!(|d, a, b| m::max(r!(a), r!(b))),
            Kind::Lt => set!(|d, a, b| bit(r!(a) < r!(b))),
            Kind::Le => set!(|d, a, b| bit(r!(a) <= r!(b))),
            Kind::Ge => set!(|d, a, b| bit(r!(a) >= r!(b))),
            Kind::Eq => set!(|d, a, b| bit(r!(a) == r!(b))),
            Kind::And => set!(|d, a, b| bit((r!(a) != 0.0) & (r!(b) != 0.0))),
            Kind::Or => set!(|d, a, b| bit((r!(a) != 0.0) | (r!(b) != 0.0))),
            Kind::AddaddL => set!(|d, a, b, c| (r!(a) + r!(b)) + r!(c)),
            Kind::AddaddR => set!(|d, a, b, c| r!(c) + (r!(a) + r!(b))),
            Kind::AddsubL => set!(|d, a, b, c| (r!(a) + r!(b)) - r!(c)),
            Kind::AddsubR => set!(|d, a, b, c| r!(c) - (r!(a) + r!(b))),
            Kind::AddmulL => set!(|d, a, b, c| (r!(a) + r!(b)) * r!(c)),
            Kind::AddmulR => set!(|d, a, b, c| r!(c) * (r!(a) + r!(b))),
            Kind::SubaddL => set!(|d, a, b, c| (r!(a) - r!(b)) + r!(c)),
            Kind::SubaddR => set!(|d, a, b, c| r!(c) + (r!(a) - r!(b))),
            Kind::SubsubL => set!(|d, a, b, c| (r!(a) - r!(b)) - r!(c)),
            Kind::SubsubR => set!(|d, a, b, c| r!(c) - (r!(a) - r!(b))),
            Kind::SubmulL => set!(|d, a, b, c| (r!(a) - r!(b)) * r!(c)),
            Kind::SubmulR => set!(|d, a, b, c| r!(c) * (r!(a) - r!(b))),
            Kind::MuladdL => set!(|d, a, b, c| (r!(a) * r!(b)) + r!(c)),
            Kind::MuladdR => set!(|d, a, b, c| r!(c) + (r!(a) * r!(b))),
            Kind::MulsubL => set!(|d, a, b, c| (r!(a) * r!(b)) - r!(c)),
            Kind::MulsubR => set!(|d, a, b, c| r!(c) - (r!(a) * r!(b))),
            Kind::MulmulL => set!(|d, a, b, c| (r!(a) * r!(b)) * r!(c)),
            Kind::MulmulR => set!(|d, a, b, c| r!(c) * (r!(a) * r!(b))),
            Kind::Mul2add => set!(|d, a, b, c, e| r!(a) * r!(b) + r!(c) * r!(e)),
            Kind::Mul2sub => set!(|d, a, b, c, e| r!(a) * r!(b) - r!(c) * r!(e)),
            Kind::MulClamp => {
                set!(|d, a, b, lo, hi| m::clamp(r!(a) * r!(b), r!(lo), r!(hi)))
            }
            Kind::Mul3add => {
                set!(|d, a, b, c, e, f, g| (r!(a) * r!(b) + r!(c) * r!(e)) + r!(f) * r!(g))
            }
            Kind::MulsubRsub => {
                set!(|d, a, b, c, e, f| (r!(c) - r!(a) * r!(b)) - r!(e) * r!(f))
            }
            Kind::DiffmulSub => {
                set!(|d, a, b, k, e, f| r!(k) * (r!(a) - r!(b)) - r!(e) * r!(f))
            }
            Kind::MulsubRmulSub => {
                set!(|d, a, b, c, e, f, g| r!(e) * (r!(c) - r!(a) * r!(b)) - r!(f) * r!(g))
            }
            Kind::AddDiffmul => set!(|d, a, b, k, x| r!(x) + r!(k) * (r!(a) - r!(b))),
            Kind::AddSummul => set!(|d, a, b, c, x| r!(x) + (r!(a) + r!(b)) * r!(c)),
            Kind::MulsubRmul => set!(|d, a, b, c, e| (r!(c) - r!(a) * r!(b)) * r!(e)),
            Kind::MuladdRmul => set!(|d, a, b, c, e| (r!(c) + r!(a) * r!(b)) * r!(e)),
            Kind::MulsubLmul => set!(|d, a, b, c, e| (r!(a) * r!(b) - r!(c)) * r!(e)),
            Kind::MuladdRdiv => set!(|d, a, b, c, e| (r!(c) + r!(a) * r!(b)) / r!(e)),
            Kind::MulsubRclamp => {
                set!(|d, a, b, c, lo, hi| m::clamp(r!(c) - r!(a) * r!(b), r!(lo), r!(hi)))
            }
            Kind::MulClampSub => {
                set!(|d, a, b, lo, hi, k, c| r!(c)
                    - r!(k) * m::clamp(r!(a) * r!(b), r!(lo), r!(hi)))
            }
            Kind::SelectSub => {
                set!(|d, c, a, b, e| (if r!(c) != 0.0 { r!(a) } else { r!(b) }) - r!(e))
            }
            Kind::GeSelect => set!(|d, a, b, x, y| if r!(a) >= r!(b) { r!(x) } else { r!(y) }),
            Kind::LtSelect => set!(|d, a, b, x, y| if r!(a) < r!(b) { r!(x) } else { r!(y) }),
            Kind::Clamp => set!(|d, a, lo, hi| m::clamp(r!(a), r!(lo), r!(hi))),
            Kind::Select => set!(|d, c, a, b| if r!(c) != 0.0 { r!(a) } else { r!(b) }),
            Kind::CachedExp => set!(|d, keep, prev, a| if r!(keep) != 0.0 {
                r!(prev)
            } else {
                m::exp(r!(a))
            }),
            Kind::SinCos => {
                let [d, dc, a, ..] = c.v;
                let (s, c) = m::sin_cos(r!(a));
                w!(d, s);
                w!(dc, c);
            }
            Kind::Fuzzy => {
                let [d, a, k, ..] = c.v;
                let x = r!(a);
                let f = self.kernels[k as usize].eval(x);
                w!(d, f);
            }
            Kind::Fuzzy2 => {
                let [d, a, b, k, ..] = c.v;
                let f = self.kernels2[k as usize].eval(r!(a), r!(b));
                w!(d, f);
            }
            Kind::All => {
                let [d, start, n_abs, n_fin, n_bool, ..] = c.v.map(|x| x as usize);
                let end = start + 2 * n_abs + n_fin + n_bool;
                let (abs, rest) = self.lists[start..end].split_at(2 * n_abs);
                let (finite, bools) = rest.split_at(n_fin);
                let mut ok = true;
                for t in abs.chunks_exact(2) {
                    ok &= m::abs(r!(t[0])) <= r!(t[1]);
                }
                // x - x is 0 for finite x, NaN otherwise; so is the sum.
                let mut z = 0.0;
                for &x in finite {
                    z += r!(x) - r!(x);
                }
                ok &= z == 0.0;
                for &x in bools {
                    ok &= r!(x) != 0.0;
                }
                w!(d, bit(ok));
            }
            Kind::HoldUnless => {
                if r!(c.v[0]) == 0.0 {
                    return command!(self.held);
                }
            }
        }
    }
    // The command first: an output may be a loaded value, which is the
    // memory slot a store is about to overwrite.
    let command = command!(self.outputs);
    for &(s, a) in &self.stores {
        w!(s, r!(a));
    }
    command
}
