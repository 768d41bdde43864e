//! `stepwise scene run FILE [--json] [--trajectory out.csv] [--out DIR [--frames N]] [--path P]`: runs a
//! particle scene (see `docs/scenes.md`) and reports its steps, every located impact, the final particles and
//! the path (fused or flat) each system ran on; with `--out` also writes SVG views of recorded frames and an
//! HTML player (`stepwise_studies::render::scene`).

use anyhow::{Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use stepwise_particles::scene::PathSpec;
use stepwise_particles::world::ParticleView;
use stepwise_particles::{Scene, SceneResult, WorldStats};
use stepwise_studies::output::prepare_dir;
use stepwise_studies::output::{Csv, num, to_json, write_atomic};
use stepwise_studies::record::{record, record_springs};
use stepwise_studies::render::scene::write_views;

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
    /// Write SVG views (side and top) of frames spread over the run, and `<scene>.html` playing them, into
    /// this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Number of frames for `--out` (default: the scene's `view.frames`, else 40); at most
    /// 120 are written, fewer if the frames would exceed 4 MB.
    #[arg(long, value_name = "N", requires = "out", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    frames: Option<u64>,
    /// Stepping path, overriding the scene's `integrator.path`: auto (the fused per-particle path for every
    /// system whose forces are local and whose scheme it runs, flat for the others), fused (every system, or
    /// exit 1 saying why one cannot), flat (every system).
    #[arg(long, value_enum, value_name = "PATH")]
    path: Option<PathArg>,
}

/// `--path`.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum PathArg {
    Auto,
    Fused,
    Flat,
}

impl From<PathArg> for PathSpec {
    fn from(p: PathArg) -> Self {
        match p {
            PathArg::Auto => PathSpec::Auto,
            PathArg::Fused => PathSpec::Fused,
            PathArg::Flat => PathSpec::Flat,
        }
    }
}

#[derive(Serialize)]
struct CollisionOut {
    /// The system's name.
    system: String,
    t: f64,
    particle: u64,
    collider: usize,
    normal_speed: f64,
    rebound_speed: f64,
}

#[derive(Serialize)]
struct ParticleOut {
    system: String,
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
    /// Per system: name, living particles at the end, impacts, counters and hash.
    systems: Vec<SystemOut>,
    /// What `--out` wrote.
    #[serde(skip_serializing_if = "Option::is_none")]
    views: Option<ViewsOut>,
}

#[derive(Serialize)]
struct SystemOut {
    name: String,
    /// `"fused"` or `"flat"`: the path the system ran on.
    path: &'static str,
    /// Why it ran on the flat path.
    #[serde(skip_serializing_if = "Option::is_none")]
    flat_reason: Option<String>,
    particles: usize,
    impacts: u64,
    emission: EmissionOut,
    state_hash: String,
}

#[derive(Serialize)]
struct ViewsOut {
    dir: String,
    html: String,
    frames: usize,
    /// Frames recorded but left out to stay within the frame and byte caps.
    dropped: usize,
    bytes: usize,
}

#[derive(Serialize)]
struct EmissionOut {
    emitted: u64,
    dropped_inside: u64,
    dropped_full: u64,
    replaced: u64,
    pair_collisions: u64,
}

fn emission(s: &WorldStats) -> EmissionOut {
    EmissionOut {
        emitted: s.emitted,
        dropped_inside: s.dropped_inside,
        dropped_full: s.dropped_full,
        replaced: s.replaced,
        pair_collisions: s.pair_collisions,
    }
}

fn report(file: &str, scene: &Scene, r: &SceneResult, views: Option<ViewsOut>) -> RunOut {
    let name = |k: usize| r.systems[k].name.clone();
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
            .zip(&r.collision_systems)
            .map(|(c, &k)| CollisionOut {
                system: name(k),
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
                system: name(p.system),
                id: p.id,
                position: p.position.into(),
                velocity: p.velocity.into(),
                age: p.age,
            })
            .collect(),
        state_hash: format!("{:016x}", r.hash),
        emission: emission(&r.stats),
        systems: r
            .systems
            .iter()
            .map(|s| SystemOut {
                name: s.name.clone(),
                path: s.path.name(),
                flat_reason: s.flat_reason.clone(),
                particles: s.living,
                impacts: s.stats.collisions,
                emission: emission(&s.stats),
                state_hash: format!("{:016x}", s.hash),
            })
            .collect(),
        views,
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
    if let Some(v) = &o.views {
        s.push_str(&format!(
            "views: {} ({} frames, {} kB{})\n",
            v.html,
            v.frames,
            v.bytes.div_ceil(1000),
            if v.dropped > 0 {
                format!(", {} frames left out to stay within the caps", v.dropped)
            } else {
                String::new()
            }
        ));
    }
    let path = |sys: &SystemOut| match &sys.flat_reason {
        Some(why) => format!("{} ({why})", sys.path),
        None => sys.path.to_string(),
    };
    if o.systems.len() > 1 {
        for sys in &o.systems {
            s.push_str(&format!(
                "system {}: {} particles at the end, {} impacts, emitted {}, path {}\n",
                sys.name,
                sys.particles,
                sys.impacts,
                sys.emission.emitted,
                path(sys)
            ));
        }
    } else if let Some(sys) = o.systems.first() {
        s.push_str(&format!("path: {}\n", path(sys)));
    }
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
            // The particle crate's error already names the file, line, column and JSON path. `--path`
            // replaces the file's `integrator.path` before the file is validated, so a file asking for
            // "fused" where a system cannot take it still runs with `--path flat` or `--path auto`; a
            // `--path fused` that cannot be honoured fails below, naming the flag.
            let scene = Scene::from_file_with_path(&a.file, a.path.map(PathSpec::from))?;
            if !scene.springs.is_empty() {
                return run_springs(&a, &file, &scene);
            }
            let failed = || match a.path {
                Some(p) => format!(
                    "{file}: the run failed (--path {} sets integrator.path)",
                    PathSpec::from(p).name()
                ),
                None => format!("{file}: the run failed"),
            };
            // Named systems add a `system` column; a scene without them keeps the published columns.
            let named = !scene.systems.is_empty();
            let mut header = vec!["t", "id", "x", "y", "z", "vx", "vy", "vz"];
            if named {
                header.push("system");
            }
            let mut csv = a.trajectory.as_ref().map(|_| Csv::new(&header));
            let mut rows = |systems: &[stepwise_particles::scene::System], output: bool| {
                let Some(csv) = csv.as_mut().filter(|_| output) else {
                    return;
                };
                for sys in systems {
                    let w = &sys.sim;
                    for s in w.alive_slots() {
                        let (p, v) = (w.position(s), w.velocity(s));
                        let mut row = vec![
                            num(w.time()),
                            w.id(s).to_string(),
                            num(p.x),
                            num(p.y),
                            num(p.z),
                            num(v.x),
                            num(v.y),
                            num(v.z),
                        ];
                        if named {
                            row.push(sys.name.clone());
                        }
                        csv.row(&row);
                    }
                }
            };
            let (result, views) = match &a.out {
                None => (scene.run_systems(&mut rows).with_context(failed)?, None),
                Some(dir) => {
                    let rec = record(&scene, a.frames.map(|n| n as usize), &mut rows)
                        .with_context(failed)?;
                    let stem = a
                        .file
                        .file_stem()
                        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
                    let w = write_views(dir, &stem, &rec, &stem)?;
                    (
                        rec.result,
                        Some(ViewsOut {
                            dir: dir.display().to_string(),
                            html: dir.join(&w.html).display().to_string(),
                            frames: w.frames.len(),
                            dropped: w.dropped,
                            bytes: w.bytes,
                        }),
                    )
                }
            };
            if let (Some(path), Some(csv)) = (&a.trajectory, &csv) {
                write_atomic(path, csv.as_str().as_bytes())?;
            }
            let o = report(&file, &scene, &result, views);
            print(&if a.json { to_json(&o) } else { table(&o) })
        }
    }
}

#[derive(Serialize)]
struct SpringRunOut {
    file: String,
    /// Always Baraff–Witkin's linearised backward Euler for spring bodies.
    scheme: String,
    dt: f64,
    duration: f64,
    t: f64,
    steps: u64,
    bodies: Vec<SpringBodyOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    views: Option<ViewsOut>,
}

#[derive(Serialize)]
struct SpringBodyOut {
    name: String,
    particles: usize,
    springs: usize,
    /// Final positions \[m\], one per particle (pinned ones included).
    positions: Vec<[f64; 3]>,
}

/// `scene run` for a scene with `springs`: its ropes and cloths are stepped by Baraff–Witkin's implicit step
/// ([`Scene::run_springs`]), reported by body, and with `--out` drawn as lines. Every scene rule is the
/// library's (it refuses particles beside the bodies at load, and the fused path where the bodies run);
/// the checks here only name this command's flags first.
fn run_springs(a: &RunArgs, file: &str, scene: &Scene) -> Result<()> {
    if let Some(PathArg::Fused) = a.path {
        anyhow::bail!(
            "--path fused: {file} has spring bodies (`springs`), which Baraff–Witkin's implicit step integrates, not the fused particle path"
        );
    }
    if a.trajectory.is_some() {
        anyhow::bail!(
            "--trajectory: {file} has spring bodies (`springs`), which write no trajectory CSV; use --json or --out"
        );
    }
    let mut steps = 0u64;
    let mut t_end = 0.0;
    let bodies = scene
        .run_springs(|t, _| {
            if t > 0.0 {
                steps += 1;
            }
            t_end = t;
        })
        .with_context(|| format!("{file}: the run failed"))?;
    let views = match &a.out {
        None => None,
        Some(dir) => {
            let stem = a
                .file
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
            let frames = a
                .frames
                .map_or(scene.view.frames.unwrap_or(40), |n| n as usize);
            // The directory is checked before the run, as the particle path's is.
            prepare_dir(dir)?;
            let rec = record_springs(scene, frames)?;
            let w = stepwise_studies::render::cloth::write(dir, &stem, &rec, &stem)?;
            Some(ViewsOut {
                dir: dir.display().to_string(),
                html: dir.join(&w.html).display().to_string(),
                frames: w.frames.len(),
                dropped: w.dropped,
                bytes: w.bytes,
            })
        }
    };
    let o = SpringRunOut {
        file: file.to_string(),
        scheme: "linear-implicit-euler".to_string(),
        dt: scene.integrator.dt,
        duration: scene.duration,
        t: t_end,
        steps,
        bodies: bodies
            .bodies
            .iter()
            .map(|b| SpringBodyOut {
                name: b.name.clone(),
                particles: b.system.n_particles(),
                springs: b.system.springs().len(),
                positions: b.positions().iter().map(|p| [p.x, p.y, p.z]).collect(),
            })
            .collect(),
        views,
    };
    if a.json {
        return print(&to_json(&o));
    }
    let mut text = format!(
        "{}: {} steps of {} s with Baraff–Witkin's linear-implicit Euler to t = {} s\n",
        o.file,
        o.steps,
        num(o.dt),
        num(o.t)
    );
    if let Some(v) = &o.views {
        text.push_str(&format!(
            "views: {} ({} frames, {} kB)\n",
            v.html,
            v.frames,
            v.bytes.div_ceil(1000)
        ));
    }
    for b in &o.bodies {
        let lowest = b
            .positions
            .iter()
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        text.push_str(&format!(
            "body {}: {} particles, {} springs, lowest y = {} m\n",
            b.name,
            b.particles,
            b.springs,
            num(lowest)
        ));
    }
    print(&text)
}
