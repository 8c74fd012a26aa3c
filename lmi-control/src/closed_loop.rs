//! closed_loop: the closed-loop check each construct call stands for, on the spec
//! re-read in [`Frame::System`](lmi_ir::reading::Frame::System) (its arguments are then
//! the closed-loop system itself): a region on the eigenvalues, an H∞ bound by a
//! Hamiltonian norm computation, an H2 bound by a Lyapunov equation paired with its
//! `h2_gram`. The match on [`Construct`] is exhaustive: a construct without a test
//! (`kyp`) gets an explicit `unchecked` line.

use lmi_ir::ir::Construct;
use lmi_ir::reading::ConstructCall;

use crate::matrix::Matrix;
use crate::systems::{self, Region};
use crate::verdict::{Check, failed};

fn arg(args: &[Option<Matrix>], k: usize) -> Option<Matrix> {
    args.get(k).and_then(|a| a.as_ref()).cloned()
}

fn scalar(args: &[Option<Matrix>], k: usize) -> Option<f64> {
    args.get(k)
        .and_then(|a| a.as_ref())
        .filter(|m| m.rows == 1 && m.cols == 1)
        .map(|m| m.data[0])
}

const NO_ARGS: &str = "unchecked: an argument has no meaning on the closed-loop system (it uses a transformed variable directly, or a non-scalar where a number is expected)";

/// The closed-loop check that a construct call stands for ([`Frame::System`]); an
/// `unchecked` line for a construct that has none. `grams` are the `h2_gram` calls an
/// `h2_lyap` may pair with (only one may match its dimensions).
pub(crate) fn construct_checks(
    call: &ConstructCall,
    grams: &[&ConstructCall],
    paired: &mut Vec<String>,
) -> Vec<Check> {
    use lmi_ir::numfmt::fmt_report;
    let name = call.constraint.as_str();
    let region = |pa: Option<Matrix>, region: Option<Region>, what: String| -> Check {
        let (Some(pa), Some(region)) = (pa, region) else {
            return Check::unchecked(name, what, NO_ARGS);
        };
        match systems::eigenvalues(&pa) {
            Ok(eigs) => {
                let m = region.min_margin(&eigs);
                Check::pass(
                    name,
                    what,
                    m,
                    0.0,
                    m > 0.0,
                    "closed-loop eigenvalues (faer), smallest signed distance inside the region",
                )
            }
            Err(e) => failed(name, &what, &e.to_string()),
        }
    };
    let s2 = |k| scalar(&call.args, k);
    let a1 = || arg(&call.args, 1);
    let show = |v: Option<f64>| v.map_or("?".to_string(), fmt_report);
    let check = match call.kind {
        Construct::Disk => region(
            a1(),
            s2(2).zip(s2(3)).map(|(c, r)| Region::Disk {
                center: c,
                radius: r,
            }),
            format!("poles in the disk |s - {}| < {}", show(s2(2)), show(s2(3))),
        ),
        Construct::HalfPlane => region(
            a1(),
            s2(2).map(|a| Region::HalfPlane { alpha: a }),
            format!("poles in Re(s) < -{}", show(s2(2))),
        ),
        Construct::Sector => region(
            a1(),
            s2(2).map(|t| Region::Sector { theta: t }),
            format!("poles in the sector of half-angle {} rad", show(s2(2))),
        ),
        Construct::Strip => region(
            a1(),
            s2(2)
                .zip(s2(3))
                .map(|(a, b)| Region::Strip { left: a, right: b }),
            format!("poles in {} < Re(s) < {}", show(s2(2)), show(s2(3))),
        ),
        Construct::Hinf | Construct::Hinf2 => {
            let what = "closed-loop H-infinity norm";
            let (Some(a), Some(b), Some(c), Some(d), Some(g)) = (
                arg(&call.args, 0),
                arg(&call.args, 1),
                arg(&call.args, 2),
                arg(&call.args, 3),
                scalar(&call.args, 4),
            ) else {
                return vec![Check::unchecked(name, what, NO_ARGS)];
            };
            let bound = if call.kind == Construct::Hinf2 {
                g.max(0.0).sqrt()
            } else {
                g
            };
            let d =
                if d.rows == 1 && d.cols == 1 && (c.rows != 1 || b.cols != 1) && d.data[0] == 0.0 {
                    Matrix::zeros(c.rows, b.cols)
                } else {
                    d
                };
            match systems::hinf_norm(&a, &b, &c, &d) {
                Ok(h) => Check::pass(
                    name,
                    what,
                    h.upper_bound,
                    bound,
                    h.upper_bound < bound,
                    format!(
                        "{} (norm {} at {} rad/s; certified upper bound shown)",
                        h.method,
                        fmt_report(h.value),
                        fmt_report(h.peak_frequency)
                    ),
                ),
                Err(e) => failed(name, what, &e.to_string()),
            }
        }
        Construct::H2Lyap => {
            let what = "closed-loop H2 norm";
            let Some(a) = arg(&call.args, 0).filter(|_| arg(&call.args, 1).is_some()) else {
                return vec![Check::unchecked(name, what, NO_ARGS)];
            };
            let g = match h2_gram_for(&a, grams) {
                Ok(g) => g,
                Err(why) => return vec![Check::unchecked(name, what, why)],
            };
            paired.push(g.constraint.clone());
            let both = h2_name(call, g);
            let Some((a, b, c, trz)) = h2_system(call, g) else {
                return vec![Check::unchecked(&both, what, NO_ARGS)];
            };
            match systems::h2_norm(&a, &b, &c) {
                Ok(h2) => Check::pass(
                    &both,
                    what,
                    h2,
                    trz.max(0.0).sqrt(),
                    h2 < trz.max(0.0).sqrt(),
                    "controllability Gramian from a Lyapunov equation, ||G||_2 = sqrt(tr(C W C'))",
                ),
                Err(e) => failed(&both, what, &e.to_string()),
            }
        }
        // Paired with an `h2_lyap` (or reported unpaired) by the caller.
        Construct::H2Gram => return vec![],
        Construct::Kyp => Check::unchecked(
            name,
            "closed-loop positive realness",
            "unchecked: no frequency-domain test of positive realness is implemented; the KYP inequality itself is checked with the recovered Lyapunov matrix",
        ),
    };
    vec![check]
}

/// The `h2_gram` call that bounds the output of an `h2_lyap` call whose state matrix is
/// `a`: the one whose B has A's rows, which must be unique; else why there is none (the
/// `unchecked` reason of the H2 check). Shared by the H2 norm check and the H2
/// channels of `response::loop_view`, so both pair alike.
pub(crate) fn h2_gram_for<'a>(
    a: &Matrix,
    grams: &[&'a ConstructCall],
) -> Result<&'a ConstructCall, String> {
    let fits: Vec<&'a ConstructCall> = grams
        .iter()
        .copied()
        .filter(|g| arg(&g.args, 1).is_some_and(|b| b.rows == a.rows))
        .collect();
    match fits.as_slice() {
        [g] => Ok(g),
        [] => Err("unchecked: no `h2_gram` constraint of matching size to pair with".into()),
        _ => {
            let names: Vec<&str> = fits.iter().map(|g| g.constraint.as_str()).collect();
            Err(format!(
                "unchecked: {} `h2_gram` constraints could pair with it ({}); which one bounds this output is ambiguous",
                fits.len(),
                names.join(", ")
            ))
        }
    }
}

/// The name of an H2 channel: `lyap+gram`, the two constraints' names.
pub(crate) fn h2_name(lyap: &ConstructCall, gram: &ConstructCall) -> String {
    format!("{}+{}", lyap.constraint, gram.constraint)
}

/// The system (A, B, C) of a paired `h2_lyap(PA, C)` and `h2_gram(X, PB, Z)` (D = 0)
/// and tr Z, whose square root bounds ‖G‖₂; `None` when an argument has no meaning
/// on the closed loop.
pub(crate) fn h2_system(
    lyap: &ConstructCall,
    gram: &ConstructCall,
) -> Option<(Matrix, Matrix, Matrix, f64)> {
    let (a, c) = (arg(&lyap.args, 0)?, arg(&lyap.args, 1)?);
    let (b, z) = (arg(&gram.args, 1)?, arg(&gram.args, 2)?);
    let trz: f64 = (0..z.rows.min(z.cols)).map(|i| z.get(i, i)).sum();
    Some((a, b, c, trz))
}
