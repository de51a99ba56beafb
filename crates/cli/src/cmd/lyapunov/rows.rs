//! The rows of a Lyapunov scan: what the outputs (CSV, plot, JSON, table) need of each speed,
//! computed from the spectrum or read from the parts of a sharded scan (`crate::shard`): the
//! single run goes through the same rows, so its outputs and the merged ones are one function
//! of the rows. A row is one item of a part: `ok V l_1..l_N e_1..e_N div mismatch zero` or
//! `err V message`, every number as the bits of its double.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Result, anyhow, bail};
use hunting_analysis::lyapunov::{LyapunovOptions, ScanPoint, lyapunov_scan};
use hunting_models::Parametric;
use hunting_ode::System;

use crate::shard::{PartFile, PartHeader, ShardSpec, mark_done, parse_f64, push_f64};

/// What the outputs need of a spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Values<const N: usize> {
    /// The exponents.
    pub exponents: [f64; N],
    /// Their standard errors.
    pub stderr: [f64; N],
    /// The mean divergence.
    pub mean_divergence: f64,
    /// Sum of the exponents minus the mean divergence.
    pub sum_mismatch: f64,
    /// The index of the exponent of the flow direction.
    pub zero_index: usize,
}

/// One speed of a scan: its values or the error's text.
#[derive(Debug, Clone, PartialEq)]
pub struct Row<const N: usize> {
    /// The speed.
    pub value: f64,
    /// The values, or why the spectrum failed.
    pub outcome: Result<Values<N>, String>,
}

impl<const N: usize> Row<N> {
    /// The row of a computed point.
    pub fn of(p: &ScanPoint<N>) -> Self {
        Self {
            value: p.value,
            outcome: match &p.outcome {
                Ok(s) => Ok(Values {
                    exponents: s.exponents,
                    stderr: s.stderr,
                    mean_divergence: s.mean_divergence,
                    sum_mismatch: s.sum_mismatch(),
                    zero_index: s.zero_exponent().0,
                }),
                Err(e) => Err(format!("{e:#}")),
            },
        }
    }

    /// The row as a part's payload (module docs).
    pub fn format(&self) -> String {
        let mut s = String::new();
        match &self.outcome {
            Ok(v) => {
                s.push_str("ok");
                push_f64(&mut s, self.value);
                for x in v.exponents.iter().chain(&v.stderr) {
                    push_f64(&mut s, *x);
                }
                push_f64(&mut s, v.mean_divergence);
                push_f64(&mut s, v.sum_mismatch);
                s.push_str(&format!(" {}", v.zero_index));
            }
            Err(m) => {
                s.push_str("err");
                push_f64(&mut s, self.value);
                s.push(' ');
                s.push_str(&m.replace(['\n', '\r'], " "));
            }
        }
        s
    }

    /// Reads back [`Row::format`].
    ///
    /// # Errors
    /// A damaged payload.
    pub fn parse(text: &str) -> Result<Self> {
        let (kind, rest) = text.split_once(' ').ok_or_else(|| anyhow!("empty row"))?;
        let (value, rest) = rest.split_once(' ').unwrap_or((rest, ""));
        let value = parse_f64(value)?;
        let outcome = match kind {
            "ok" => {
                let tok: Vec<&str> = rest.split(' ').collect();
                if tok.len() != 2 * N + 3 {
                    bail!("a row of {} fields, not {}", tok.len(), 2 * N + 3);
                }
                let mut exponents = [0.0; N];
                let mut stderr = [0.0; N];
                for i in 0..N {
                    exponents[i] = parse_f64(tok[i])?;
                    stderr[i] = parse_f64(tok[N + i])?;
                }
                Ok(Values {
                    exponents,
                    stderr,
                    mean_divergence: parse_f64(tok[2 * N])?,
                    sum_mismatch: parse_f64(tok[2 * N + 1])?,
                    zero_index: tok[2 * N + 2].parse().map_err(|_| anyhow!("bad index"))?,
                })
            }
            "err" => Err(rest.to_string()),
            _ => bail!("unknown row kind '{kind}'"),
        };
        Ok(Self { value, outcome })
    }
}

/// Computes the speeds of `shard` not yet in its part, each appended to the part as it
/// finishes (on `threads` threads taking speeds from a queue), then marks the part done.
/// Returns the number of speeds computed.
///
/// # Errors
/// The part cannot be opened or written; invalid settings.
#[allow(clippy::too_many_arguments)]
pub fn run_shard<S, const N: usize, const D: usize>(
    model: &S,
    speeds: &[f64],
    x0: [f64; N],
    opts: &LyapunovOptions,
    header: &PartHeader,
    shard: ShardSpec,
    threads: usize,
) -> Result<(usize, usize)>
where
    S: System<N> + Parametric + Clone + Sync,
{
    let part = PartFile::open(header, false, true)?;
    let todo: Vec<usize> = (0..speeds.len())
        .filter(|&i| shard.owns(i) && !part.rows().contains_key(&i))
        .collect();
    let next = AtomicUsize::new(0);
    let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| {
                while let Some(&i) = todo.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let done =
                        lyapunov_scan::<_, _, N, D>(model, "V", &[speeds[i]], x0, opts, |_| {})
                            .map_err(anyhow::Error::from)
                            .and_then(|p| {
                                let p = p.first().ok_or_else(|| anyhow!("no result"))?;
                                part.append(i, &Row::of(p).format())
                            });
                    if let Err(e) = done {
                        failure
                            .lock()
                            .unwrap_or_else(|e| e.into_inner())
                            .get_or_insert(e);
                        next.store(todo.len(), Ordering::Relaxed);
                    }
                }
            });
        }
    });
    if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    let owned = shard.owned(speeds.len());
    mark_done(part.path(), owned)?;
    Ok((todo.len(), owned))
}

/// The rows of all speeds from the parts of a sharded scan, in speed order.
///
/// # Errors
/// A part of other inputs, an incomplete or damaged part.
pub fn merged_rows<const N: usize>(
    parts: &[PartHeader],
    identity: &str,
    speeds: usize,
) -> Result<Vec<Row<N>>> {
    let mut rows: Vec<Option<Row<N>>> = vec![None; speeds];
    for p in parts {
        if p.inputs != identity || p.items != speeds {
            bail!(
                "the inputs of {} differ from those of this merge (a parameter file or the program changed since the shards ran?); rerun the shards",
                p.path.display()
            );
        }
        let part = PartFile::open(p, false, false)?;
        let missing: Vec<usize> = (0..speeds)
            .filter(|&i| p.shard.owns(i) && !part.rows().contains_key(&i))
            .collect();
        if !missing.is_empty() {
            return Err(p.incomplete(&missing));
        }
        for (&i, text) in part.rows() {
            if i < speeds && p.shard.owns(i) {
                rows[i] = Some(
                    Row::parse(text)
                        .map_err(|e| anyhow!("part {}, item {i}: {e}", p.path.display()))?,
                );
            }
        }
    }
    rows.into_iter()
        .enumerate()
        .map(|(i, r)| r.ok_or_else(|| anyhow!("no part holds speed {i}")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_exactly() {
        let ok = Row::<2> {
            value: 10.1,
            outcome: Ok(Values {
                exponents: [0.1, -1.0 / 3.0],
                stderr: [1e-300, f64::NAN],
                mean_divergence: -2.5,
                sum_mismatch: 5e-17,
                zero_index: 1,
            }),
        };
        let back = Row::<2>::parse(&ok.format()).unwrap();
        assert_eq!(back.format(), ok.format());
        assert_eq!(back.value, 10.1);
        let err = Row::<2> {
            value: 12.0,
            outcome: Err("step size underflow at t = 3".into()),
        };
        assert_eq!(Row::<2>::parse(&err.format()).unwrap(), err);
        assert!(Row::<2>::parse("ok 1 2").is_err());
    }
}
