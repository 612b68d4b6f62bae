//! Expansion of a sweep into variants: how the lists combine (cartesian or
//! zip), the values of each variant, and the fingerprints.

use super::{at, invalid, Mode, Sweep, Variant};
use crate::sweep::{fingerprint, SweepError, MAX_VARIANTS};

impl Sweep {
    /// Number of combinations of parameter values.
    pub fn combinations(&self) -> usize {
        self.combination_count().unwrap_or(usize::MAX)
    }

    fn combination_count(&self) -> Result<usize, SweepError> {
        let origin = &self.origin;
        match self.mode {
            Mode::Zip => {
                let Some(first) = self.parameters.first() else {
                    return Ok(1);
                };
                if let Some(p) = self
                    .parameters
                    .iter()
                    .find(|p| p.values.len() != first.values.len())
                {
                    let lengths: Vec<String> = self
                        .parameters
                        .iter()
                        .map(|p| format!("{} has {}", p.name, p.values.len()))
                        .collect();
                    return Err(invalid(
                        at(origin, &self.text, p.key_span.start),
                        format!(
                            "mode = \"zip\" takes the lists together, so they need equal \
                             lengths: {}",
                            lengths.join(", ")
                        ),
                    ));
                }
                Ok(first.values.len())
            }
            Mode::Cartesian => self.parameters.iter().try_fold(1usize, |n, p| {
                n.checked_mul(p.values.len())
                    .filter(|&n| n <= MAX_VARIANTS)
                    .ok_or_else(|| {
                        invalid(
                            format!("{origin}: "),
                            format!("the cartesian product exceeds {MAX_VARIANTS} variants"),
                        )
                    })
            }),
        }
    }

    /// Index into each parameter's values of combination `c`.
    pub fn value_indices(&self, c: usize) -> Vec<usize> {
        match self.mode {
            Mode::Zip => vec![c; self.parameters.len()],
            Mode::Cartesian => {
                let mut rest = c;
                let mut indices = vec![0; self.parameters.len()];
                for (i, p) in self.parameters.iter().enumerate().rev() {
                    indices[i] = rest % p.values.len();
                    rest /= p.values.len();
                }
                indices
            }
        }
    }

    /// The swept values of variant `id` (one per parameter).
    pub fn values(&self, id: usize) -> Vec<&toml::Value> {
        let c = id / self.repeat as usize;
        self.value_indices(c)
            .into_iter()
            .zip(&self.parameters)
            .map(|(i, p)| &p.values[i])
            .collect()
    }

    /// `name = value, ...` of variant `id`.
    pub fn describe(&self, id: usize) -> String {
        let parts: Vec<String> = self
            .parameters
            .iter()
            .zip(self.values(id))
            .map(|(p, v)| format!("{} = {v}", p.name))
            .collect();
        if parts.is_empty() {
            "the base scenario".into()
        } else {
            parts.join(", ")
        }
    }

    /// Builds and validates every variant, computing fingerprints.
    pub(super) fn expand(&mut self) -> Result<(), SweepError> {
        let combinations = self.combination_count()?;
        let total = combinations
            .checked_mul(self.repeat as usize)
            .filter(|&n| n <= MAX_VARIANTS)
            .ok_or_else(|| {
                invalid(
                    format!("{}: ", self.origin),
                    format!(
                        "{combinations} combinations x repeat {} exceed {MAX_VARIANTS} variants",
                        self.repeat
                    ),
                )
            })?;
        let mut variants = Vec::with_capacity(total);
        let mut first_error: Option<SweepError> = None;
        let mut invalid_count = 0usize;
        for c in 0..combinations {
            let scenario = match self.combination_scenario(c) {
                Ok(s) => s,
                Err((location, reason)) => {
                    invalid_count += 1;
                    if first_error.is_none() {
                        let id = c * self.repeat as usize;
                        first_error = Some(SweepError::Variant {
                            location,
                            id,
                            parameters: self.describe(id),
                            reason,
                            more: String::new(),
                        });
                    }
                    continue;
                }
            };
            let canonical = toml::to_string(&scenario).map_err(|e| {
                invalid(
                    format!("{}: ", self.origin),
                    format!("combination {c}: {e}"),
                )
            })?;
            let solver = &scenario.solver;
            let substep = scenario.substep();
            let substeps_per_frame = crate::substep::substeps_per_frame(solver.frame_dt, substep);
            let frame_dt = substeps_per_frame as f64 * substep;
            // ("auto" resolves to the rule's substep of this build: it is
            // part of what the variant is)
            let canonical = match solver.substep {
                crate::scenario::Substep::Auto => format!("{canonical}\n# substep = {substep:e}\n"),
                crate::scenario::Substep::Seconds(_) => canonical,
            };
            let frames = (solver.duration / frame_dt).round().max(1.0) as u64;
            for r in 0..self.repeat {
                let id = c * self.repeat as usize + r as usize;
                variants.push(Variant {
                    id,
                    repeat: r,
                    combination: c,
                    fingerprint: fingerprint(format!("{canonical}\nrepeat = {r}\n").as_bytes()),
                    substep,
                    substeps_per_frame,
                    frames,
                    warmup_cycles: solver.warmup_cycles,
                });
            }
        }
        if let Some(mut e) = first_error {
            if let SweepError::Variant { more, .. } = &mut e {
                if invalid_count > 1 {
                    *more = format!(
                        " [{invalid_count} of {combinations} combinations are invalid; the \
                         first is shown]"
                    );
                }
            }
            return Err(e);
        }
        let mut whole = format!("mode = {}\nrepeat = {}\n", self.mode.name(), self.repeat);
        for p in &self.parameters {
            whole.push_str(&format!("parameter {} = {}\n", p.name, p.key));
        }
        for v in &variants {
            whole.push_str(&v.fingerprint);
            whole.push('\n');
        }
        self.fingerprint = fingerprint(whole.as_bytes());
        self.variants = variants;
        Ok(())
    }
}
