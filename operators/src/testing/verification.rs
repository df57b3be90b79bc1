//! The verification table of `clip verify`: every entry of the operator catalogue, in each
//! precision it supports, through [`try_check_operator`], with its apply time.

use std::time::Instant;

use num_complex::Complex;

use crate::catalogue::{builtin, builtin_complex, builtin_real, CatalogueSizes, Entry};
use crate::testing::{random_vector, seeded_rng, try_check_operator, CheckOptions};
use crate::{LinearOperator, OperatorError, Scalar};

/// One row of the table.
#[derive(Debug, Clone)]
pub struct VerifyRow {
    /// Operator name.
    pub name: String,
    /// Domain shape, as text.
    pub domain: String,
    /// Range shape, as text.
    pub range: String,
    /// Precision (`f32`, `f64`, `c32`, `c64`).
    pub precision: &'static str,
    /// Worst dot-test error.
    pub dot_error: f64,
    /// Tolerance it was held to.
    pub rtol: f64,
    /// Operator norm estimate.
    pub opnorm: f64,
    /// Median seconds of one forward plus one adjoint application.
    pub seconds_per_apply: f64,
    /// Failed criteria (empty when the operator passed).
    pub failures: Vec<String>,
}

impl VerifyRow {
    /// Whether every criterion held.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

fn median_apply_seconds<T: Scalar>(op: &dyn LinearOperator<T>) -> f64 {
    let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(1));
    let y: Vec<T> = random_vector(op.range().len(), &mut seeded_rng(2));
    let mut out = vec![T::zero(); op.range().len()];
    let mut back = vec![T::zero(); op.domain().len()];
    let mut scratch = vec![T::zero(); op.scratch_len()];
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            op.apply(&mut out, &x, &mut scratch);
            op.apply_adjoint(&mut back, &y, &mut scratch);
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Checks every entry and measures its apply time.
///
/// # Errors
/// An entry that refused its sizes.
pub fn verify_all<T: Scalar>(entries: Vec<Entry<T>>) -> Result<Vec<VerifyRow>, OperatorError> {
    let options = CheckOptions {
        dense_limit: 1 << 14,
        ..CheckOptions::default()
    };
    entries
        .into_iter()
        .map(|entry| {
            let op = entry.operator?;
            let (report, failures) = match try_check_operator(&*op, &options) {
                Ok(r) => (r, Vec::new()),
                Err(e) => (e.report, e.failures),
            };
            Ok(VerifyRow {
                name: report.name,
                domain: report.domain.to_string(),
                range: report.range.to_string(),
                precision: report.precision,
                dot_error: report.dot_error,
                rtol: report.rtol,
                opnorm: report.opnorm.norm,
                seconds_per_apply: median_apply_seconds(&*op),
                failures,
            })
        })
        .collect()
}

/// Every entry of the [`catalogue`](crate::catalogue) at `sizes`, in every precision it supports
/// (f32, f64, c32, c64; the FFTs in c32 and c64, the real FFT in f32 and f64), checked and timed: what `clip verify` prints.
///
/// # Errors
/// An entry that refuses the sizes (at the catalogue's own sizes none does).
pub fn verify_builtin(sizes: &CatalogueSizes) -> Result<Vec<VerifyRow>, OperatorError> {
    let seed = 42;
    let mut rows = verify_all(builtin::<f32>(sizes, seed))?;
    rows.extend(verify_all(builtin::<f64>(sizes, seed))?);
    rows.extend(verify_all(builtin_real::<f32>(sizes))?);
    rows.extend(verify_all(builtin_real::<f64>(sizes))?);
    rows.extend(verify_all(builtin_complex::<f32>(sizes))?);
    rows.extend(verify_all(builtin_complex::<f64>(sizes))?);
    rows.extend(verify_all(builtin::<Complex<f32>>(sizes, seed))?);
    rows.extend(verify_all(builtin::<Complex<f64>>(sizes, seed))?);
    Ok(rows)
}

/// Formats the rows as an aligned text table.
pub fn format_table(rows: &[VerifyRow]) -> String {
    let mut s = format!(
        "{:<44} {:<14} {:<14} {:<4} {:>10} {:>8} {:>11} {:>12}  {}\n",
        "operator", "domain", "range", "prec", "dot err", "rtol", "||A||", "fwd+adj ms", "status"
    );
    for r in rows {
        let name: String = r.name.chars().take(44).collect();
        s.push_str(&format!(
            "{:<44} {:<14} {:<14} {:<4} {:>10.2e} {:>8.0e} {:>11.4e} {:>12.3}  {}\n",
            name,
            r.domain,
            r.range,
            r.precision,
            r.dot_error,
            r.rtol,
            r.opnorm,
            r.seconds_per_apply * 1e3,
            if r.passed() {
                "ok".to_string()
            } else {
                format!("FAIL: {}", r.failures.join("; "))
            }
        ));
    }
    s
}
