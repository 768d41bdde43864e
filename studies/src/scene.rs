//! `stepwise scene run FILE [--json] [--trajectory out.csv]`: runs a particle scene (see `docs/scenes.md`)
//! and reports its steps, every located impact and the final particles.

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use stepwise_particles::{Scene, SceneResult};
use stepwise_studies::output::{Csv, num, to_json, write_atomic};

/// `stepwise scene ...`.
#[derive(Subcommand, Debug)]
pub enum SceneCommand {
    /// Run a JSON scene to its duration: impacts and final particles as a table or JSON.
    Run(RunArgs),
}

/// Arguments of `stepwise scene run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The scene file (JSON, SI units; see docs/scenes.md).
    file: PathBuf,
    /// Print JSON: steps, collisions and the final particles.
    #[arg(long)]
    json: bool,
    /// Also write `t,id,x,y,z,vx,vy,vz` rows of every particle at t = 0 and every `output_dt` (default dt)
    /// to this CSV file.
    #[arg(long, value_name = "FILE")]
    trajectory: Option<PathBuf>,
}

#[derive(Serialize)]
struct CollisionOut {
    t: f64,
    particle: u64,
    collider: usize,
    normal_speed: f64,
    rebound_speed: f64,
}

#[derive(Serialize)]
struct ParticleOut {
    id: u64,
    position: [f64; 3],
    velocity: [f64; 3],
    age: f64,
}

#[derive(Serialize)]
struct RunOut {
    file: String,
    scheme: String,
    dt: f64,
    duration: f64,
    t: f64,
    steps: u64,
    collisions: Vec<CollisionOut>,
    particles: Vec<ParticleOut>,
    /// FNV-1a hash of the final ids, positions and velocities (bits), as 16 hex digits.
    state_hash: String,
    /// Emitter and particle–particle counters.
    emission: EmissionOut,
}

#[derive(Serialize)]
struct EmissionOut {
    emitted: u64,
    dropped_inside: u64,
    dropped_full: u64,
    replaced: u64,
    pair_collisions: u64,
}

fn report(file: &str, scene: &Scene, r: &SceneResult) -> RunOut {
    RunOut {
        file: file.to_string(),
        scheme: scene.integrator.scheme.clone(),
        dt: scene.integrator.dt,
        duration: scene.duration,
        t: r.t,
        steps: r.steps,
        collisions: r
            .collisions
            .iter()
            .map(|c| CollisionOut {
                t: c.t,
                particle: c.particle,
                collider: c.collider,
                normal_speed: c.normal_speed,
                rebound_speed: c.rebound_speed,
            })
            .collect(),
        particles: r
            .particles
            .iter()
            .map(|p| ParticleOut {
                id: p.id,
                position: p.position.into(),
                velocity: p.velocity.into(),
                age: p.age,
            })
            .collect(),
        state_hash: format!("{:016x}", r.hash),
        emission: EmissionOut {
            emitted: r.stats.emitted,
            dropped_inside: r.stats.dropped_inside,
            dropped_full: r.stats.dropped_full,
            replaced: r.stats.replaced,
            pair_collisions: r.stats.pair_collisions,
        },
    }
}

fn table(o: &RunOut) -> String {
    let mut s = format!(
        "{}: {} steps of {} s with {} to t = {} s, {} impacts\n",
        o.file,
        o.steps,
        num(o.dt),
        o.scheme,
        num(o.t),
        o.collisions.len()
    );
    let e = &o.emission;
    if e.emitted + e.dropped_inside + e.dropped_full + e.pair_collisions > 0 {
        s.push_str(&format!(
            "emitted {}, dropped inside obstacles {}, dropped with the pool full {}, replaced {}, particle-particle impacts {}\n",
            e.emitted, e.dropped_inside, e.dropped_full, e.replaced, e.pair_collisions
        ));
    }
    if !o.collisions.is_empty() {
        let rows: Vec<Vec<String>> = o
            .collisions
            .iter()
            .map(|c| {
                vec![
                    num(c.t),
                    c.particle.to_string(),
                    c.collider.to_string(),
                    num(c.normal_speed),
                    num(c.rebound_speed),
                ]
            })
            .collect();
        let header = ["t [s]", "particle", "collider", "in [m/s]", "out [m/s]"].map(String::from);
        s.push_str("\nImpacts\n");
        s.push_str(&stepwise_studies::output::aligned_table(&header, &rows));
    }
    let rows: Vec<Vec<String>> = o
        .particles
        .iter()
        .map(|p| {
            let v = |a: [f64; 3]| format!("({}, {}, {})", num(a[0]), num(a[1]), num(a[2]));
            vec![p.id.to_string(), v(p.position), v(p.velocity), num(p.age)]
        })
        .collect();
    let header = ["id", "position [m]", "velocity [m/s]", "age [s]"].map(String::from);
    s.push_str("\nParticles at the end\n");
    s.push_str(&stepwise_studies::output::aligned_table(&header, &rows));
    s
}

fn print(text: &str) -> Result<()> {
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|_| o.flush()) {
        // A closed pipe (`stepwise scene run x.json | head`) is not an error of the run.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to stdout"),
    }
}

/// Runs `stepwise scene ...`.
pub fn run(cmd: SceneCommand) -> Result<()> {
    match cmd {
        SceneCommand::Run(a) => {
            let file = a.file.display().to_string();
            // The particle crate's error already names the file, line, column and JSON path.
            let scene = Scene::from_file(&a.file)?;
            let mut csv = a
                .trajectory
                .as_ref()
                .map(|_| Csv::new(&["t", "id", "x", "y", "z", "vx", "vy", "vz"]));
            let result = scene
                .run(|w| {
                    if let Some(csv) = csv.as_mut() {
                        for s in w.pool.alive_slots() {
                            let (p, v) = (w.pool.position[s], w.pool.velocity[s]);
                            csv.row(&[
                                num(w.t),
                                w.pool.id[s].to_string(),
                                num(p.x),
                                num(p.y),
                                num(p.z),
                                num(v.x),
                                num(v.y),
                                num(v.z),
                            ]);
                        }
                    }
                })
                .with_context(|| format!("{file}: the run failed"))?;
            if let (Some(path), Some(csv)) = (&a.trajectory, &csv) {
                write_atomic(path, csv.as_str().as_bytes())?;
            }
            let o = report(&file, &scene, &result);
            print(&if a.json { to_json(&o) } else { table(&o) })
        }
    }
}
