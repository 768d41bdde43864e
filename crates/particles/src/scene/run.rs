//! The frame loop: every system (and every spring body) stepped in step on the ODE crate's fixed time grid
//! ([`stepwise_ode::FixedOptions::grid`]), the last step shortened to land on `duration`.

use super::result::SceneResult;
use super::schema::{PathSpec, Scene};
use super::system::System;
use crate::Error;
use crate::springs::SpringBodies;
use crate::world::{ParticleView, World};

impl Scene {
    /// Runs the scene on the flat path to `duration` (the last step shortened to land on it), calling
    /// `sample(world)` at t = 0 and at every output instant, once per system in scene order. The results
    /// are those of [`Scene::run_systems`] on either path (to the bit for fused pools below 16 384 slots,
    /// whose passes are not split into tasks; to rounding above).
    pub fn run(&self, mut sample: impl FnMut(&World)) -> Result<SceneResult, Error> {
        self.run_systems_on(PathSpec::Flat, |systems, output| {
            if output {
                for w in systems.iter().filter_map(System::world) {
                    sample(w);
                }
            }
        })
    }

    /// Runs the scene to `duration` on the path `integrator.path` asks for, every system in step, calling
    /// `observe(systems, output)` at t = 0 and after every frame step; `output` says whether this is an
    /// output instant (`integrator.output_dt`).
    pub fn run_systems(&self, observe: impl FnMut(&[System], bool)) -> Result<SceneResult, Error> {
        self.run_systems_on(self.path(), observe)
    }

    /// [`Scene::run_systems`] on `path` (see [`Scene::build_systems_on`]). A scene with `springs` is refused
    /// at `springs` (its bodies run with [`Scene::run_springs`]; the particle systems' run would ignore
    /// them).
    pub fn run_systems_on(
        &self,
        path: PathSpec,
        mut observe: impl FnMut(&[System], bool),
    ) -> Result<SceneResult, Error> {
        let mut systems = self.build_systems_on(path)?;
        let dt = systems[0].sim.dt();
        let out_dt = self.integrator.output_dt.unwrap_or(dt);
        let frames = Frames::new(dt, self.duration)?;
        observe(&systems, true);
        let mut next_out = out_dt;
        frames.run(|i, n, _, t_next| {
            for s in &mut systems {
                s.sim.step(t_next - s.sim.time())?;
                s.sim.set_time(t_next);
            }
            // Output at the first frame at or after each output instant (to rounding).
            let output = t_next >= next_out * (1.0 - 1e-9) || i == n;
            if output {
                while next_out <= t_next * (1.0 + 1e-9) {
                    next_out += out_dt;
                }
            }
            observe(&systems, output);
            Ok(())
        })?;
        Ok(SceneResult::of(&systems))
    }

    /// Runs the scene's spring bodies (`springs`) to `duration` at `integrator.dt` (the last step shortened
    /// to land on it), calling `observe(t, bodies)` at t = 0 and after every step. A scene without springs
    /// runs no bodies; `integrator.path` `"fused"` (from the file or an override) is refused.
    pub fn run_springs(
        &self,
        mut observe: impl FnMut(f64, &SpringBodies),
    ) -> Result<SpringBodies, Error> {
        self.springs_path()?;
        let mut bodies = self.build_springs()?;
        let frames = Frames::new(self.integrator.dt, self.duration)?;
        observe(0.0, &bodies);
        frames.run(|_, _, t, t_next| {
            bodies.step(t_next - t)?;
            observe(t_next, &bodies);
            Ok(())
        })?;
        Ok(bodies)
    }
}

impl SpringBodies {
    /// Runs the bodies of `scene` to its `duration`: [`Scene::run_springs`] (prefer it).
    pub fn run(scene: &Scene, observe: impl FnMut(f64, &SpringBodies)) -> Result<Self, Error> {
        scene.run_springs(observe)
    }
}

/// The one frame loop of a scene, for particle systems and spring bodies alike: the ODE crate's fixed grid
/// over [0, duration] with the frame step (its times are exact multiples, the last one `duration`).
struct Frames {
    grid: stepwise_ode::kernel::Grid,
}

impl Frames {
    fn new(dt: f64, duration: f64) -> Result<Self, Error> {
        let grid = stepwise_ode::FixedOptions::new(dt, duration)
            .map_err(Error::Ode)?
            .grid(0.0);
        Ok(Frames { grid })
    }

    /// Calls `frame(i, n, t, t_next)` for the steps i = 1..=n from grid time t to t_next.
    fn run(
        &self,
        mut frame: impl FnMut(u64, u64, f64, f64) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let n = self.grid.steps();
        let mut t = 0.0;
        for i in 1..=n {
            let t_next = self.grid.time(i);
            frame(i, n, t, t_next)?;
            t = t_next;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PathSpec, Scene, SimPath};
    use crate::Error;

    /// Two systems over a ground and a ball: `free` (local forces only) and `grains` (particle collisions
    /// when `coupled`).
    fn two_systems(coupled: bool) -> Scene {
        let json = format!(
            r#"{{"format_version": 1, "seed": 9, "duration": 0.6,
            "integrator": {{"scheme": "rk4", "dt": 0.01}},
            "forces": [{{"type": "gravity", "g": [0, -9.81, 0]}}, {{"type": "drag", "k": 0.01}}],
            "colliders": [{{"type": "plane", "origin": [0, 0, 0], "normal": [0, 1, 0], "restitution": 0.6}},
                          {{"type": "sphere", "center": [0.2, 0.4, 0], "radius": 0.2}}],
            "systems": [
              {{"name": "free", "emitters": [{{"shape": {{"type": "cone", "apex": [0, 0.05, 0],
                "axis": [0, 1, 0], "half_angle": 0.4}}, "speed": {{"min": 2, "max": 3}}, "radius": 0.01,
                "lifetime": 0.4, "rate": 200}}], "pool": {{"capacity": 60, "when_full": "replace-oldest"}}}},
              {{"name": "grains", "particle_collisions": {coupled},
                "emitters": [{{"shape": {{"type": "box", "min": [-0.3, 0.6, -0.1], "max": [0.3, 0.9, 0.1]}},
                "radius": 0.02, "rate": 100}}]}}]}}"#
        );
        Scene::from_json(&json, "two_systems").unwrap()
    }

    /// Loading validates a scene once and keeps its plan; the first run builds from that plan. A second
    /// run, or a run after a field changed, validates again: a changed field is never ignored and an
    /// invalid one never runs. `duration`, which only the run reads, may change without a new plan.
    #[test]
    fn a_scene_is_validated_once_and_again_only_when_changed() {
        let sc = two_systems(false);
        assert!(sc.prebuilt.lock().is_some(), "loading keeps its plan");
        let first = sc.run_systems(|_, _| {}).unwrap();
        assert!(sc.prebuilt.lock().is_none(), "the first run takes it");
        let again = sc.run_systems(|_, _| {}).unwrap();
        assert_eq!((again.hash, again.steps), (first.hash, first.steps));

        let mut bad = two_systems(false);
        bad.integrator.dt = -1.0;
        assert!(matches!(
            bad.run_systems(|_, _| {}),
            Err(Error::InvalidInput { field, .. }) if field == "integrator.dt"
        ));
        let mut finer = two_systems(false);
        finer.integrator.dt = 0.005;
        assert_eq!(finer.run_systems(|_, _| {}).unwrap().steps, 2 * first.steps);

        let mut shorter = two_systems(false);
        shorter.duration = 0.3;
        let half = shorter.run_systems(|_, _| {}).unwrap();
        assert_eq!(half.steps, first.steps / 2);
        assert!(
            shorter.prebuilt.lock().is_none(),
            "a new duration keeps the plan"
        );
        // A copy of a loaded scene has no plan of its own and makes one at its run.
        let copy = two_systems(false).clone();
        assert!(copy.prebuilt.lock().is_none());
        assert_eq!(copy.run_systems(|_, _| {}).unwrap().hash, first.hash);
    }

    /// A spring scene has no particle systems to build: asking for them is an error at `springs`, not
    /// an empty default system.
    #[test]
    fn spring_scenes_build_no_particle_systems() {
        let rope = Scene::from_json(ROPE, "rope.json").unwrap();
        for r in [rope.build_systems().map(|_| ()), rope.build().map(|_| ())] {
            assert!(
                matches!(&r, Err(Error::InvalidInput { field, .. }) if field == "springs"),
                "{r:?}"
            );
        }
    }

    /// Auto runs the local systems fused and the coupled one flat, with the flat path's results to the bit;
    /// forced fused on the coupled one is an error at `integrator.path`.
    #[test]
    fn auto_dispatches_per_system_and_matches_the_flat_path() {
        for coupled in [false, true] {
            let sc = two_systems(coupled);
            let auto = sc.run_systems(|_, _| {}).unwrap();
            let flat = sc.run(|_| {}).unwrap();
            let want = if coupled {
                [SimPath::Fused, SimPath::Flat]
            } else {
                [SimPath::Fused, SimPath::Fused]
            };
            assert_eq!(
                auto.systems.iter().map(|s| s.path).collect::<Vec<_>>(),
                want
            );
            assert!(flat.systems.iter().all(|s| s.path == SimPath::Flat));
            assert_eq!(auto.hash, flat.hash);
            assert_eq!(auto.particles, flat.particles);
            assert_eq!(auto.collisions, flat.collisions);
            // `pair_tests` counts the exact path searches, which the fused path's hull bound mostly skips.
            let work = |mut s: crate::WorldStats| {
                s.pair_tests = 0;
                s
            };
            assert_eq!(work(auto.stats), work(flat.stats));
            // Births, impacts and replacements all happened, so the comparison saw them.
            assert!(
                auto.stats.replaced > 0 && auto.collisions.len() > 20,
                "{:?}",
                auto.stats
            );
            let fused = sc.run_systems_on(PathSpec::Fused, |_, _| {});
            match (coupled, fused) {
                (false, Ok(r)) => assert_eq!(r.hash, flat.hash),
                (true, Err(Error::InvalidInput { field, what })) => {
                    assert_eq!(field, "integrator.path");
                    assert!(what.contains("systems[1].particle_collisions"), "{what}");
                }
                (_, other) => panic!("coupled {coupled}: {:?}", other.map(|r| r.hash)),
            }
        }
    }

    /// A file asking for `"fused"` where a system cannot take it is refused at load, unless an override
    /// replaces its `integrator.path` first; the override is then what the systems are built on.
    #[test]
    fn a_path_override_replaces_the_files_fused_before_it_is_checked() {
        let text = r#"{"format_version": 1, "duration": 0.1,
            "integrator": {"scheme": "rk4", "dt": 0.01, "path": "fused"},
            "forces": [{"type": "gravity", "g": [0, -9.81, 0]}],
            "systems": [{"name": "a", "particles": [{"position": [0, 1, 0]}]},
                        {"name": "b", "particle_collisions": true,
                         "particles": [{"position": [0, 1, 0], "radius": 0.1}]}]}"#;
        match Scene::from_json(text, "forced.json") {
            Err(Error::Parse {
                line, path, what, ..
            }) => {
                assert_eq!((line, path.as_str()), (2, "integrator.path"));
                assert!(
                    what.contains("'b'") && what.contains("particle_collisions"),
                    "{what}"
                );
            }
            other => panic!("{:?}", other.map(|s| s.path())),
        }
        for (over, want) in [
            (PathSpec::Flat, [SimPath::Flat, SimPath::Flat]),
            (PathSpec::Auto, [SimPath::Fused, SimPath::Flat]),
        ] {
            let s = Scene::from_json_with_path(text, "forced.json", Some(over)).unwrap();
            assert_eq!(s.path(), over);
            let r = s.run_systems(|_, _| {}).unwrap();
            assert_eq!(r.systems.iter().map(|s| s.path).collect::<Vec<_>>(), want);
            assert_eq!(r.steps, 10);
        }
        // A fused override is not checked at load but where the systems are built.
        let s = Scene::from_json_with_path(text, "forced.json", Some(PathSpec::Fused)).unwrap();
        assert!(matches!(
            s.build_systems(),
            Err(Error::InvalidInput { field, .. }) if field == "integrator.path"
        ));
        // No override is the plain loader.
        assert!(Scene::from_json_with_path(text, "forced.json", None).is_err());
    }

    /// A short pinned rope, as the CLI tests' `ROPE`.
    const ROPE: &str = r#"{"format_version":1,"duration":0.1,
      "integrator":{"scheme":"linear-implicit-euler","dt":0.01},
      "forces":[{"type":"gravity","g":[0,-9.81,0]}],
      "springs":[{"type":"rope","n":5,"length":1.0,"mass":0.1,"start":[0,2,0],
        "direction":[1,0,0],"stiffness":2000,"pin":"first"}]}"#;

    /// The rule the CLI alone used to hold is the library's: a scene with `springs` that also holds
    /// particles, emitters or systems is refused at load, at that key, in the CLI's words; the particle
    /// systems' run refuses spring scenes at `springs` instead of ignoring the bodies; and the fused path
    /// is refused for spring bodies, from the file at load and from an override where they run.
    #[test]
    fn spring_scenes_hold_only_spring_bodies() {
        let with = |key: &str, value: &str| {
            ROPE.replacen(
                "\"springs\"",
                &format!("\"{key}\":{value},\n\"springs\""),
                1,
            )
        };
        for (key, value) in [
            ("particles", r#"[{"position":[0,1,0]}]"#),
            (
                "emitters",
                r#"[{"shape":{"type":"point","at":[0,1,0]},"rate":10}]"#,
            ),
            (
                "systems",
                r#"[{"name":"a","particles":[{"position":[0,1,0]}]}]"#,
            ),
        ] {
            match Scene::from_json(&with(key, value), "rope.json") {
                Err(Error::Parse {
                    path, what, line, ..
                }) => {
                    assert_eq!(
                        (path.as_str(), what.as_str()),
                        (key, super::super::SPRINGS_ONLY)
                    );
                    assert_eq!(line, 4, "{key}");
                }
                other => panic!("{key}: {:?}", other.map(|s| s.springs.len())),
            }
        }
        assert!(super::super::SPRINGS_ONLY.contains(
            "a scene with `springs` runs its spring bodies only; move its particles, emitters or systems \
             to a separate scene"
        ));
        let rope = Scene::from_json(ROPE, "rope.json").unwrap();
        assert!(matches!(
            rope.run_systems(|_, _| {}),
            Err(Error::InvalidInput { field, .. }) if field == "springs"
        ));
        let mut steps = 0;
        let bodies = rope
            .run_springs(|t, _| steps += usize::from(t > 0.0))
            .unwrap();
        assert_eq!((steps, bodies.bodies.len()), (10, 1));
        let fused = ROPE.replace("\"dt\":0.01", "\"dt\":0.01,\"path\":\"fused\"");
        assert!(matches!(
            Scene::from_json(&fused, "rope.json"),
            Err(Error::Parse { path, .. }) if path == "integrator.path"
        ));
        let over = Scene::from_json_with_path(ROPE, "rope.json", Some(PathSpec::Fused)).unwrap();
        assert!(matches!(
            over.run_springs(|_, _| {}),
            Err(Error::InvalidInput { field, .. }) if field == "integrator.path"
        ));
    }
}
