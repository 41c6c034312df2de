//! One ONNX model made runnable by tract, loaded once from bytes.

use std::time::Instant;

use tract_onnx::prelude::*;

use crate::error::{tract_error, ModelError, Result};

/// An optimised tract plan with one fixed-shape f32 input and one f32 output.
///
/// The typed graph is decluttered, the ops that [`crate::kernels`] computes faster are
/// swapped in (bit-identical), then tract optimises it; the plan is built once.
///
/// Every [`OnnxModel::run`] spawns a fresh state from the plan, so recurrent state never
/// carries from one window to the next (the ONNX GRU/LSTM start from zeros each call).
#[derive(Debug)]
pub struct OnnxModel {
    name: String,
    plan: Arc<TypedRunnableModel>,
    input_shape: Vec<usize>,
    output_shape: Vec<usize>,
}

impl OnnxModel {
    /// Parses, type-checks and optimises the model. Shapes come from the file itself,
    /// which must declare them fully (no symbolic batch dimension).
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Self> {
        Self::build(name, bytes, true)
    }

    /// The same plan with tract's own ops only (no [`crate::kernels`]): what the timing
    /// tools compare the kernels against (`measure-times --tract-only`).
    pub fn from_bytes_tract_only(name: &str, bytes: &[u8]) -> Result<Self> {
        Self::build(name, bytes, false)
    }

    fn build(name: &str, bytes: &[u8], kernels: bool) -> Result<Self> {
        let what = format!("model {name}");
        let model = tract_onnx::onnx()
            .model_for_read(&mut &bytes[..])
            .map_err(|e| tract_error(&what, e))?
            .into_typed()
            .and_then(|m| m.into_decluttered())
            .map_err(|e| tract_error(&what, e))?;
        let shape_of = |fact: &TypedFact, port: &str| -> Result<Vec<usize>> {
            fact.shape
                .as_concrete()
                .map(|s| s.to_vec())
                .ok_or_else(|| ModelError::Config(format!("{name}: {port} shape {:?} is not fixed", fact.shape)))
        };
        let input_shape = shape_of(model.input_fact(0).map_err(|e| tract_error(&what, e))?, "input")?;
        let output_shape = shape_of(model.output_fact(0).map_err(|e| tract_error(&what, e))?, "output")?;
        let mut model = model;
        if kernels {
            crate::kernels::substitute(&mut model).map_err(|e| tract_error(&what, e))?;
        }
        let plan = model
            .into_optimized()
            .and_then(|m| m.into_runnable())
            .map_err(|e| tract_error(&what, e))?;
        Ok(OnnxModel {
            name: name.to_string(),
            plan,
            input_shape,
            output_shape,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn input_shape(&self) -> &[usize] {
        &self.input_shape
    }

    pub fn output_shape(&self) -> &[usize] {
        &self.output_shape
    }

    pub fn input_len(&self) -> usize {
        self.input_shape.iter().product()
    }

    /// Where a run split into `parts` ends each part: indices into the plan's order of
    /// evaluation, non-decreasing, `parts` of them, the last the plan's length. The parts
    /// take about the same time: each node is timed here, the least of three runs on a
    /// zero input (tract's count of multiply-adds misjudges small convolutions by a factor
    /// of twenty). The cut points decide only how a run's cost is shared among the calls
    /// of [`OnnxModel::advance`], never its result or the call that completes it.
    pub fn split(&self, parts: usize) -> Vec<usize> {
        let len = self.plan.order_without_consts().len();
        let parts = parts.max(1);
        let mut cost = vec![f64::INFINITY; len];
        let zeros = vec![0.0; self.input_len()];
        for _ in 0..3 {
            let Ok(mut run) = self.start(&zeros) else { break };
            for (i, c) in cost.iter_mut().enumerate() {
                let t0 = Instant::now();
                if self.advance(&mut run, i + 1).is_err() {
                    break;
                }
                *c = c.min(t0.elapsed().as_secs_f64());
            }
        }
        if cost.iter().any(|c| !c.is_finite()) {
            cost.fill(1.0);
        }
        let total: f64 = cost.iter().sum();
        let mut ends = Vec::with_capacity(parts);
        let (mut i, mut sum) = (0, 0.0);
        for k in 1..parts {
            let due = total * k as f64 / parts as f64;
            while i < len && sum + 0.5 * cost[i] < due {
                sum += cost[i];
                i += 1;
            }
            ends.push(i);
        }
        ends.push(len);
        ends
    }

    /// Starts a run on `input` (as [`OnnxModel::run`] takes it) that [`OnnxModel::advance`]
    /// carries on part by part and [`OnnxModel::finish`] ends: the outputs equal `run`'s,
    /// bit for bit.
    ///
    /// # Errors
    /// As [`OnnxModel::run`].
    pub fn start(&self, input: &[f32]) -> Result<PartialRun> {
        let tensor = self.tensor(input)?;
        let state =
            TypedSimpleState::new_from_inputs(&self.plan, tvec!(tensor.into_tvalue())).map_err(|e| self.fail(e))?;
        Ok(PartialRun { state, done: 0 })
    }

    /// Evaluates the plan's nodes from where `run` stands up to `end` (an index of
    /// [`OnnxModel::split`]).
    ///
    /// # Errors
    /// When tract fails.
    pub fn advance(&self, run: &mut PartialRun, end: usize) -> Result<()> {
        let order = self.plan.order_without_consts();
        let end = end.min(order.len());
        while run.done < end {
            run.state.compute_one(order[run.done]).map_err(|e| self.fail(e))?;
            run.done += 1;
        }
        Ok(())
    }

    /// The outputs of a run, after evaluating whatever nodes are left.
    ///
    /// # Errors
    /// When tract fails.
    pub fn finish(&self, mut run: PartialRun) -> Result<Vec<f32>> {
        self.advance(&mut run, usize::MAX)?;
        let outputs = run.state.outputs().map_err(|e| self.fail(e))?;
        self.output(&outputs)
    }

    /// Runs the model on one input laid out in the input shape's row-major order.
    ///
    /// # Errors
    /// When `input.len()` differs from the input shape's element count, or tract fails.
    pub fn run(&self, input: &[f32]) -> Result<Vec<f32>> {
        let tensor = self.tensor(input)?;
        let outputs = self.plan.run(tvec!(tensor.into_tvalue())).map_err(|e| self.fail(e))?;
        self.output(&outputs)
    }

    /// The input as a tensor of the input shape, after checking its length.
    fn tensor(&self, input: &[f32]) -> Result<Tensor> {
        if input.len() != self.input_len() {
            return Err(ModelError::Shape {
                what: format!("the input of {}", self.name),
                expected: self.input_shape.clone(),
                found: vec![input.len()],
            });
        }
        Tensor::from_shape(&self.input_shape, input).map_err(|e| self.fail(e))
    }

    fn output(&self, outputs: &[TValue]) -> Result<Vec<f32>> {
        let view = outputs[0].to_plain_array_view::<f32>().map_err(|e| self.fail(e))?;
        Ok(view.iter().copied().collect())
    }

    /// A tract error with the model's name (formatted only on failure: a call allocates
    /// nothing for it).
    fn fail(&self, e: impl std::fmt::Debug) -> ModelError {
        tract_error(&format!("model {}", self.name), e)
    }
}

/// A run of an [`OnnxModel`] carried out over several calls ([`OnnxModel::start`]).
pub struct PartialRun {
    state: TypedSimpleState,
    /// Nodes of the plan's order evaluated so far.
    done: usize,
}

impl std::fmt::Debug for PartialRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PartialRun")
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

impl PartialRun {
    /// Nodes evaluated so far.
    pub fn done(&self) -> usize {
        self.done
    }
}
