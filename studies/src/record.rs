//! Scene runs recorded for the movies (data; [`crate::render`] draws them): a particle scene with a frame
//! recorder ([`record`]), and a scene of spring bodies at even frame times ([`record_springs`]). The only
//! module besides the studies and `reproduce` that runs a solver.

use stepwise_particles::cloth::End;
use stepwise_particles::cloth_scene::SpringBodies;
use stepwise_particles::frames::{Frame, Recorder};
use stepwise_particles::scene::{ColliderSpec, System, View};
use stepwise_particles::visual::VisualMaterial;
use stepwise_particles::world::ParticleView;
use stepwise_particles::{Scene, SceneResult, Shape, Vec3};

/// A scene run with its recorded frames.
#[derive(Debug, Clone)]
pub struct SceneRecording {
    /// The run's result (as `stepwise scene run` reports it).
    pub result: SceneResult,
    /// The frames, at the view's frame times.
    pub frames: Vec<Frame>,
    /// System names, in scene order.
    pub names: Vec<String>,
    /// System looks, in scene order.
    pub materials: Vec<VisualMaterial>,
    /// The obstacles.
    pub shapes: Vec<Shape>,
    /// The validated view settings (with the frame count actually used).
    pub view: View,
}

/// Runs `scene`, recording `frames` frames (default: the scene's `view.frames`) evenly over its duration;
/// `also(systems, output)` sees every step as [`Scene::run_systems`] shows it (for trajectories).
pub fn record(
    scene: &Scene,
    frames: Option<usize>,
    mut also: impl FnMut(&[System], bool),
) -> std::result::Result<SceneRecording, stepwise_particles::Error> {
    let mut view = scene.view()?;
    if let Some(n) = frames {
        view.frames = n.max(1);
    }
    let mut recorder = Recorder::new(
        Recorder::even_times(view.frames, scene.duration),
        view.trail,
        scene.integrator.dt,
    );
    let mut names = Vec::new();
    let mut materials = Vec::new();
    let mut shapes = Vec::new();
    let result = scene.run_systems(|systems, output| {
        if names.is_empty() {
            names = systems.iter().map(|s| s.name.clone()).collect();
            materials = systems.iter().map(|s| s.material.clone()).collect();
            shapes = systems[0].sim.colliders().iter().map(|c| c.shape).collect();
        }
        recorder.observe(systems[0].sim.time(), systems.iter().map(|s| &s.sim));
        also(systems, output);
    })?;
    Ok(SceneRecording {
        result,
        frames: recorder.into_frames(),
        names,
        materials,
        shapes,
        view,
    })
}

/// The drawn structure of one spring body: its structural segments and its pinned particles.
#[derive(Debug, Clone)]
pub struct BodyShape {
    /// The segments drawn (particle index pairs), as the body lists them.
    pub segments: Vec<(usize, usize)>,
    /// The pinned particles.
    pub pins: Vec<usize>,
}

/// The particle positions of every spring body at one frame time.
#[derive(Debug, Clone)]
pub struct SpringFrame {
    /// The time of the step recorded.
    pub t: f64,
    /// Per body, every particle's position.
    pub positions: Vec<Vec<Vec3>>,
}

/// A run of a scene's spring bodies, recorded at even frame times.
#[derive(Debug, Clone)]
pub struct SpringRecording {
    /// Per body, what is drawn.
    pub bodies: Vec<BodyShape>,
    /// The frames.
    pub frames: Vec<SpringFrame>,
    /// The scene's obstacles.
    pub colliders: Vec<ColliderSpec>,
}

/// Runs the spring bodies of `scene` to its duration, recording `frames` frames (at least 2) evenly in time:
/// at each frame time the first step at or after it (to half a step).
pub fn record_springs(
    scene: &Scene,
    frames: usize,
) -> std::result::Result<SpringRecording, stepwise_particles::Error> {
    let frames = frames.max(2);
    let dt = scene.integrator.dt;
    let times: Vec<f64> = (0..frames)
        .map(|k| scene.duration * k as f64 / (frames - 1) as f64)
        .collect();
    let mut next = 0;
    let mut out = Vec::with_capacity(frames);
    let mut bodies = Vec::new();
    SpringBodies::run(scene, |t, all| {
        if bodies.is_empty() {
            bodies = all
                .bodies
                .iter()
                .map(|b| BodyShape {
                    segments: b.segments.clone(),
                    pins: (0..b.system.n_particles())
                        .filter(|&k| matches!(b.system.role(k), End::Pinned(_)))
                        .collect(),
                })
                .collect();
        }
        while next < times.len() && t >= times[next] - 0.5 * dt {
            out.push(SpringFrame {
                t,
                positions: all.bodies.iter().map(|b| b.positions()).collect(),
            });
            next += 1;
        }
    })?;
    Ok(SpringRecording {
        bodies,
        frames: out,
        colliders: scene.colliders.clone(),
    })
}
