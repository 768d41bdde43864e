//! `stepwise list`: the schemes and problems this build knows, from the registries.

use super::out;
use anyhow::Result;
use clap::Args;
use serde::Serialize;
use stepwise_ode::{schemes, zoo};
use stepwise_studies::output::to_json;

/// Arguments of `stepwise list`.
#[derive(Args, Debug)]
pub struct ListArgs {
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct SchemeRow {
    name: String,
    order: u32,
    family: String,
    explicit: bool,
    implicit: bool,
    symplectic: bool,
    adaptive: bool,
    evals_per_step: usize,
    summary: String,
}

#[derive(Serialize)]
struct ProblemRow {
    name: String,
    dim: usize,
    t0: f64,
    t_end: f64,
    components: Vec<String>,
    reference: String,
    second_order: bool,
    summary: String,
}

#[derive(Serialize)]
struct ListOut {
    schemes: Vec<SchemeRow>,
    problems: Vec<ProblemRow>,
}

fn list() -> ListOut {
    let schemes = schemes::REGISTRY
        .iter()
        .map(|i| {
            let s = i.scheme();
            SchemeRow {
                name: i.name.to_string(),
                order: i.order,
                family: stepwise_studies::study::family_name(&s).into(),
                adaptive: i.adaptive,
                explicit: !s.is_implicit(),
                implicit: s.is_implicit(),
                symplectic: i.symplectic,
                evals_per_step: s.evals_per_step(),
                summary: i.summary.to_string(),
            }
        })
        .collect();
    let problems = zoo::all()
        .into_iter()
        .map(|e| ProblemRow {
            name: e.name.into(),
            dim: e.problem.dim(),
            t0: e.t0,
            t_end: e.t_end,
            components: e.components.iter().map(|c| c.to_string()).collect(),
            reference: match &e.reference {
                zoo::Reference::Exact => "exact".into(),
                zoo::Reference::Values { .. } => "reference values".into(),
                #[allow(unreachable_patterns)]
                _ => "other".into(),
            },
            second_order: e.accepts_verlet(),
            summary: e.summary.into(),
        })
        .collect();
    ListOut { schemes, problems }
}

/// Runs `stepwise list`.
pub fn run(a: ListArgs) -> Result<()> {
    let l = list();
    if a.json {
        out(&to_json(&l))?;
    } else {
        let h = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let rows: Vec<Vec<String>> = l
            .schemes
            .iter()
            .map(|s| {
                vec![
                    s.name.clone(),
                    s.order.to_string(),
                    if s.implicit { "implicit" } else { "explicit" }.into(),
                    if s.symplectic { "symplectic" } else { "-" }.into(),
                    if s.adaptive { "adaptive" } else { "fixed" }.into(),
                    s.family.clone(),
                    s.summary.clone(),
                ]
            })
            .collect();
        let mut text = String::from("Schemes\n");
        text.push_str(&stepwise_studies::output::aligned_table(
            &h(&[
                "name",
                "order",
                "kind",
                "symplectic",
                "step",
                "family",
                "summary",
            ]),
            &rows,
        ));
        text.push_str("\nProblems\n");
        let rows: Vec<Vec<String>> = l
            .problems
            .iter()
            .map(|p| vec![p.name.clone(), p.dim.to_string(), p.summary.clone()])
            .collect();
        // Summaries are left-aligned text: pad the name column only.
        let w = rows.iter().map(|r| r[0].len()).max().unwrap_or(4);
        for r in rows {
            text.push_str(&format!("{:<w$}  dim {:<2} {}\n", r[0], r[1], r[2]));
        }
        out(&text)?;
    }
    Ok(())
}
