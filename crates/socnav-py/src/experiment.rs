//! `ExperimentPlanCore`: the SARL vs SARL_f experiment and the objective-order study
//! (`socnav experiment sarl-f | orders`, [`socnav_experiment`]) cut into the stages a
//! scheduler runs one by one (a Ray Tune trial per training, a Ray task per evaluation):
//! `trainings()` lists them, `train(...)` runs one exactly as the experiment would
//! ([`train_into`]: resumed from its checkpoint, reused when finished), `evaluate(...)`
//! one cell of the evaluation, and `report(...)` writes `results.json` and `report.md`
//! once every training is done ([`run_sarl_f`] / [`run_orders`], which reuse every
//! finished stage), so the files are the CLI's.

use crate::errors::value_error;
use crate::train::PyObserver;
use pyo3::prelude::*;
use socnav_experiment::{
    ExperimentError, ExperimentObserver, Method, OrdersPlan, OrdersRequest, Outcome, Quiet,
    SarlFPlan, SarlFRequest, Trained, evaluate_model, run_orders, run_sarl_f, train_into, trained,
};
use std::path::PathBuf;

impl ExperimentObserver for PyObserver {}

/// Which experiment.
#[derive(Clone, Debug)]
enum Plan {
    SarlF(SarlFPlan),
    Orders(OrdersPlan),
}

/// An experiment's plan, its stages and its report.
#[pyclass(module = "socnav._socnav")]
pub struct ExperimentPlanCore {
    plan: Plan,
}

fn experiment_error(e: socnav_experiment::ExperimentError) -> PyErr {
    value_error(e)
}

impl ExperimentPlanCore {
    /// The SARL vs SARL_f plan a training or evaluation of `order` belongs to.
    fn sub_plan(&self, order: Option<Vec<String>>) -> PyResult<SarlFPlan> {
        match (&self.plan, order) {
            (Plan::SarlF(p), None) => Ok(p.clone()),
            (Plan::Orders(p), Some(order)) => {
                if !p.orders().contains(&order) {
                    return Err(value_error(format!(
                        "order: {} is not an order of the study's objectives ({})",
                        order.join(","),
                        p.objectives.join(", ")
                    )));
                }
                Ok(p.order_plan(&order))
            }
            (Plan::SarlF(_), Some(_)) => Err(value_error(
                "order: a SARL vs SARL_f plan has one order (its own); give none",
            )),
            (Plan::Orders(_), None) => Err(value_error(
                "order: the order study's stages each need their order",
            )),
        }
    }
}

#[pymethods]
impl ExperimentPlanCore {
    /// `kind` is `sarl_f` (SARL vs SARL_f at each of `humans`, the `methods` given) or
    /// `orders` (SARL_f for every order of `objectives` at `humans[0]`). The schedule is
    /// `config` (a training TOML), the quick preset, or CrowdNav's (20,000 RL episodes for
    /// `sarl_f`, 10,000 for `orders`), with `episodes` overriding its RL length.
    #[new]
    #[pyo3(signature = (kind, output, humans, quick=false, config=None, episodes=None,
                        test_episodes=500, order=None, objectives=None, methods=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kind: &str,
        output: PathBuf,
        humans: Vec<u32>,
        quick: bool,
        config: Option<PathBuf>,
        episodes: Option<usize>,
        test_episodes: usize,
        order: Option<&str>,
        objectives: Option<Vec<String>>,
        methods: Option<Vec<String>>,
        seed: u64,
    ) -> PyResult<Self> {
        let plan = match kind {
            "sarl_f" => {
                if objectives.is_some() {
                    return Err(value_error("objectives: only for the orders study"));
                }
                let request = SarlFRequest {
                    humans,
                    episodes,
                    quick,
                    config,
                    test_episodes,
                    order: order.map(String::from),
                    methods: methods.unwrap_or_else(|| vec!["sarl".into(), "sarl_f".into()]),
                    seed,
                    output,
                };
                let plan = request.plan().map_err(|e| match e {
                    ExperimentError::UnknownMethod { name } => {
                        value_error(format!("methods: {name}: allowed sarl, sarl_f"))
                    }
                    other => experiment_error(other),
                })?;
                plan.validate().map_err(experiment_error)?;
                Plan::SarlF(plan)
            }
            "orders" => {
                if order.is_some() || methods.is_some() {
                    return Err(value_error(
                        "order, methods: the orders study trains SARL_f with every order of \
                         its objectives; give objectives",
                    ));
                }
                let [humans] = humans[..] else {
                    return Err(value_error(format!(
                        "humans: the orders study runs at one human count, {} given",
                        humans.len()
                    )));
                };
                let request = OrdersRequest {
                    objectives: objectives.unwrap_or_else(|| {
                        ["collision", "discomfort", "goal"]
                            .map(String::from)
                            .to_vec()
                    }),
                    humans,
                    episodes,
                    quick,
                    config,
                    test_episodes,
                    seed,
                    output,
                };
                let plan = request.plan().map_err(experiment_error)?;
                plan.validate().map_err(experiment_error)?;
                Plan::Orders(plan)
            }
            other => {
                return Err(value_error(format!(
                    "experiment: unknown experiment `{other}`: allowed sarl_f, orders"
                )));
            }
        };
        Ok(Self { plan })
    }

    /// `sarl_f` or `orders`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.plan {
            Plan::SarlF(_) => "sarl_f",
            Plan::Orders(_) => "orders",
        }
    }

    /// The output directory.
    #[getter]
    fn output(&self) -> PathBuf {
        match &self.plan {
            Plan::SarlF(p) => p.output.clone(),
            Plan::Orders(p) => p.output.clone(),
        }
    }

    /// Threads one training computes its gradients on (the schedule's `batch_parts`): the
    /// CPUs a scheduler should give each training.
    #[getter]
    fn batch_parts(&self) -> usize {
        match &self.plan {
            Plan::SarlF(p) => p.schedule.config.batch_parts,
            Plan::Orders(p) => p.schedule.config.batch_parts,
        }
    }

    /// The schedule in one line (for logs and reports).
    fn schedule_summary(&self) -> String {
        match &self.plan {
            Plan::SarlF(p) => p.schedule.summary(),
            Plan::Orders(p) => p.schedule.summary(),
        }
    }

    /// Every training this call of the experiment runs, in the CLI's order: `(humans,
    /// method, order or None, run directory, finished)`.
    #[allow(clippy::type_complexity)]
    fn trainings(&self) -> Vec<(u32, &'static str, Option<Vec<String>>, PathBuf, bool)> {
        match &self.plan {
            Plan::SarlF(p) => p
                .humans
                .iter()
                .flat_map(|&h| {
                    Method::ALL
                        .into_iter()
                        .filter(|m| p.methods.contains(m))
                        .map(move |m| (h, m))
                })
                .map(|(h, m)| {
                    let dir = p.train_dir(h, m);
                    (h, m.name(), None, dir.clone(), trained(&dir, m))
                })
                .collect(),
            Plan::Orders(p) => p
                .orders()
                .into_iter()
                .map(|order| {
                    let dir = p.order_plan(&order).train_dir(p.humans, Method::SarlF);
                    let done = trained(&dir, Method::SarlF);
                    (p.humans, Method::SarlF.name(), Some(order), dir, done)
                })
                .collect(),
        }
    }

    /// Runs one training as the experiment does (continued from its checkpoint, reused when
    /// finished), with the GIL released; `callback(event)` as in `socnav.train` (a truthy
    /// value stops it after a checkpoint). Returns `done` or `stopped`.
    #[pyo3(signature = (humans, method, order=None, callback=None))]
    fn train(
        &self,
        py: Python<'_>,
        humans: u32,
        method: &str,
        order: Option<Vec<String>>,
        callback: Option<Py<PyAny>>,
    ) -> PyResult<&'static str> {
        let method: Method = method
            .parse()
            .map_err(|e| value_error(format!("method: {e}")))?;
        let plan = self.sub_plan(order)?;
        if !plan.humans.contains(&humans) {
            return Err(value_error(format!(
                "humans: {humans} is not a human count of the plan ({:?})",
                plan.humans
            )));
        }
        let dir = plan.train_dir(humans, method);
        let config = plan.training_config(method);
        let mut observer = PyObserver::new(callback);
        let result = py.detach(|| train_into(&dir, config, humans, method, &mut observer));
        if let Some(e) = observer.error {
            return Err(e);
        }
        Ok(match result.map_err(experiment_error)? {
            Trained::Done => "done",
            Trained::Stopped => "stopped",
        })
    }

    /// Evaluates (or reads back) one cell: the model trained at `train` humans with
    /// `method` on the plan's test cases at `test` humans, written where the report looks
    /// for it. Returns its `metrics.json` as text.
    #[pyo3(signature = (train, method, test, order=None))]
    fn evaluate(
        &self,
        py: Python<'_>,
        train: u32,
        method: &str,
        test: u32,
        order: Option<Vec<String>>,
    ) -> PyResult<String> {
        let method: Method = method
            .parse()
            .map_err(|e| value_error(format!("method: {e}")))?;
        let plan = self.sub_plan(order)?;
        for (name, h) in [("train", train), ("test", test)] {
            if !plan.humans.contains(&h) {
                return Err(value_error(format!(
                    "{name}: {h} is not a human count of the plan ({:?})",
                    plan.humans
                )));
            }
        }
        if !trained(&plan.train_dir(train, method), method) {
            return Err(value_error(format!(
                "{method} at {train} humans is not trained yet ({})",
                plan.train_dir(train, method).display()
            )));
        }
        let metrics = py
            .detach(|| evaluate_model(&plan, train, method, test, &mut Quiet))
            .map_err(experiment_error)?;
        serde_json::to_string(&metrics).map_err(value_error)
    }

    /// Writes `results.json` and `report.md` (quoting `command` as the way it was made)
    /// once every training is finished, evaluating what is not evaluated yet, and returns
    /// the report's Markdown; `None` while trainings are missing (nothing is trained here).
    fn report(&self, py: Python<'_>, command: &str) -> PyResult<Option<String>> {
        let outcome = match &self.plan {
            Plan::SarlF(p) => {
                let all = SarlFPlan {
                    methods: Vec::new(),
                    ..p.clone()
                };
                py.detach(|| run_sarl_f(&all, command, &mut Quiet))
            }
            Plan::Orders(p) => {
                let missing = p.orders().into_iter().any(|o| {
                    !trained(
                        &p.order_plan(&o).train_dir(p.humans, Method::SarlF),
                        Method::SarlF,
                    )
                });
                if missing {
                    return Ok(None);
                }
                py.detach(|| run_orders(p, command, &mut Quiet))
            }
        }
        .map_err(experiment_error)?;
        Ok(match outcome {
            Outcome::Complete(report) => Some(report.markdown),
            Outcome::Incomplete { .. } | Outcome::Stopped => None,
        })
    }
}
