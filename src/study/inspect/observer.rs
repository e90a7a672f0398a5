//! The observer that builds the ray tree as `Scene::Ray` walks it.

use super::*;

/// Builds the [`RayStep`] tree from the observer's events.
#[derive(Debug)]
struct TreeBuilder<'w> {
    world: &'w World<f32>,
    stack: Vec<RayStep>,
    root: Option<RayStep>,
}

fn opt_t(t: f32) -> Option<f32> {
    (t != f32::INFINITY).then_some(t)
}

pub(super) fn rgb(c: &Color<f32>) -> [f32; 3] {
    [c.r, c.g, c.b]
}

impl TreeBuilder<'_> {
    #[allow(clippy::expect_used, reason = "the tracer's events come inside a ray")]
    fn node(&mut self) -> &mut RayStep {
        self.stack.last_mut().expect("events come inside a ray")
    }
    #[allow(
        clippy::expect_used,
        reason = "the tracer calls a light's steps only after its hit and light began"
    )]
    fn light(&mut self) -> &mut LightStep {
        let hit = self.node().hit.as_mut().expect("lights come after the hit");
        hit.lights.last_mut().expect("a light has begun")
    }
    fn shadow_step(&mut self) -> &mut ShadowStep {
        self.light().shadow.get_or_insert_with(|| ShadowStep {
            ray: RayVector {
                origin: [0.0; 3],
                direction: [0.0; 3],
            },
            tests: Vec::new(),
            blocker: None,
            t: None,
            dist: 0.0,
            lit: true,
        })
    }
}

impl TraceObserver<f32> for TreeBuilder<'_> {
    fn ray(&mut self, n: i32, v: &Vector<f32>, f: f32) {
        self.stack.push(RayStep {
            depth: n,
            ray: v.into(),
            factor: f,
            tests: Vec::new(),
            winner: None,
            t: None,
            hit: None,
            color_after: [0.0; 3],
        });
    }
    fn intersect(&mut self, shadow: bool, object: usize, t: f32) {
        let test = Test {
            object,
            t: opt_t(t),
        };
        if shadow {
            self.shadow_step().tests.push(test);
        } else {
            self.node().tests.push(test);
        }
    }
    fn closest(&mut self, shadow: bool, tmin: f32, object: Option<usize>) {
        if shadow {
            let s = self.shadow_step();
            s.blocker = object;
            s.t = opt_t(tmin);
        } else {
            let n = self.node();
            n.winner = object;
            n.t = opt_t(tmin);
        }
    }
    fn surface(&mut self, object: usize, p: &Vector<f32>, un: &Vector<f32>) {
        self.node().hit = Some(HitStep {
            object,
            kind: ShapeKind::of(&self.world.objects[object].shape),
            point: [p.x, p.y, p.z],
            normal: [un.dx, un.dy, un.dz],
            lights: Vec::new(),
            reflection: None,
        });
    }
    #[allow(
        clippy::expect_used,
        reason = "the tracer calls light only after the hit of its ray"
    )]
    fn light(&mut self, light: usize, us: &Vector<f32>) {
        let hit = self.node().hit.as_mut().expect("lights come after the hit");
        hit.lights.push(LightStep {
            light,
            us: [us.dx, us.dy, us.dz],
            shadow: None,
            diff: None,
            diffuse_added: None,
            color_after_diffuse: None,
            specular: None,
        });
    }
    fn shadow(&mut self, ray: &Vector<f32>, dist: f32, lit: bool) {
        let s = self.shadow_step();
        s.ray = ray.into();
        s.dist = dist;
        s.lit = lit;
    }
    fn diffuse(&mut self, diff: f32, added: &Color<f32>, i: &Color<f32>) {
        let l = self.light();
        l.diff = Some(diff);
        l.diffuse_added = Some(rgb(added));
        l.color_after_diffuse = Some(rgb(i));
    }
    fn specular(&mut self, ur: &Vector<f32>, spec: f32, added: &Color<f32>, i: &Color<f32>) {
        self.light().specular = Some(SpecularStep {
            ur: [ur.dx, ur.dy, ur.dz],
            spec,
            added: rgb(added),
            color_after: rgb(i),
        });
    }
    #[allow(
        clippy::expect_used,
        reason = "the tracer's events nest: ray_done follows its ray"
    )]
    fn ray_done(&mut self, _n: i32, i: &Color<f32>) {
        let mut node = self.stack.pop().expect("ray_done follows ray");
        node.color_after = rgb(i);
        match self.stack.last_mut() {
            Some(parent) => {
                if let Some(hit) = parent.hit.as_mut() {
                    hit.reflection = Some(Box::new(node));
                }
            }
            None => self.root = Some(node),
        }
    }
}

/// Traces the ray tree of the pixel at column `x`, world height `z`, with
/// the observer, and returns it with the final colour.
#[allow(
    clippy::expect_used,
    reason = "ray_observed always ends the primary ray with ray_done"
)]
pub fn trace_pixel(world: &World<f32>, x: i32, z: i32) -> (RayStep, Color<f32>) {
    let mut builder = TreeBuilder {
        world,
        stack: Vec::new(),
        root: None,
    };
    let mut i = world.ambient;
    world.ray_observed(0, world.primary_ray(x, z), 1.0, &mut i, &mut builder);
    let root = builder.root.expect("the primary ray returns");
    (root, i)
}
