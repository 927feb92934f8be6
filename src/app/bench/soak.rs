//! `vkshade bench --soak`: the resident set over many frames in one renderer and over many
//! renderer lifetimes (issue 10), with a stated bound on its growth; a non-zero exit when it
//! grows past it. Not a timed test: `.ci/soak` runs it.
//!
//! The set is read from `/proc/self/smaps` after a warm-up (by then the frame slots, the
//! encoder threads, the allocator's blocks and the driver's caches exist, so whatever grows
//! later grows per frame or per lifetime) and again at the end. Each frame is drawn and read
//! back; each lifetime creates a renderer (instance, device, pipelines), uploads the scene,
//! draws one frame and drops it all.
//!
//! The bound applies to the resident set less the anonymous executable mappings, which are a
//! JIT's machine code (llvmpipe's: every pipeline a renderer creates is compiled into them);
//! their growth is printed beside it. On lavapipe 22.3 they grow by exactly one page (4 KiB)
//! per renderer lifetime, and the rest levels off after a few hundred lifetimes (+324 KiB from
//! lifetime 100 to 1000, none after 700); heaptrack over 300 lifetimes finds 46 KiB of heap
//! never freed in all, every byte of it allocated inside `libvulkan_lvp.so`.

use super::super::errors::{BenchError, Result};
use vkshade::error::Error;
use vkshade::frame::RenderOptions;
use vkshade::renderer::{Renderer, RendererDesc};
use vkshade::scene::Scene;

/// Counts and bounds of a soak run.
#[derive(Debug, Clone, Copy)]
pub struct Soak {
    /// Frames drawn in one renderer.
    pub frames: usize,
    /// Renderers created, used for one frame and dropped.
    pub lifetimes: usize,
    /// Allowed growth of the resident set after the warm-up, in KiB, for each phase.
    pub max_growth_kib: u64,
}

/// The resident set, split into the anonymous executable mappings (a JIT's code: llvmpipe
/// compiles every pipeline to machine code there) and the rest, in KiB.
#[derive(Debug, Clone, Copy)]
struct Resident {
    total: u64,
    jit_code: u64,
}

impl Resident {
    /// What the bound applies to: everything but the JIT's code.
    fn bounded(&self) -> i64 {
        (self.total - self.jit_code) as i64
    }
}

/// The resident set at the two points of one phase.
struct Growth {
    warm: Resident,
    end: Resident,
}

impl Growth {
    /// Growth of the bounded part, KiB.
    fn kib(&self) -> i64 {
        self.end.bounded() - self.warm.bounded()
    }

    fn jit_kib(&self) -> i64 {
        self.end.jit_code as i64 - self.warm.jit_code as i64
    }
}

/// Runs both phases on the scene and prints what the resident set did; an error when either
/// grew by more than the bound.
pub fn run(soak: &Soak, desc: &RendererDesc, scene: &Scene) -> Result<()> {
    let options = RenderOptions::default();
    println!(
        "soak: {} frames in one renderer, then {} renderer lifetimes; {}x{}, {} triangles; \
         allowed growth after the warm-up (less JIT code) {} KiB",
        soak.frames,
        soak.lifetimes,
        scene.image.width,
        scene.image.height,
        scene.triangle_count(),
        soak.max_growth_kib
    );
    let frames = {
        let mut renderer = Renderer::new(desc)?;
        let gpu = renderer.prepare(scene)?;
        let first = renderer.draw(&gpu, scene, &options)?;
        phase("frames", soak.frames, || {
            let frame = renderer.draw(&gpu, scene, &options)?;
            if frame != first {
                return Err(BenchError::SoakFrameDiffers.into());
            }
            Ok(())
        })?
    };
    let lifetimes = phase("lifetimes", soak.lifetimes, || {
        let mut renderer = Renderer::new(desc)?;
        renderer.render(scene, &options)?;
        Ok(())
    })?;
    let grew: Vec<(&'static str, i64)> = [("frames", &frames), ("lifetimes", &lifetimes)]
        .iter()
        .filter(|(_, g)| g.kib() > soak.max_growth_kib as i64)
        .map(|(name, g)| (*name, g.kib()))
        .collect();
    if !grew.is_empty() {
        return Err(BenchError::SoakGrew { max_kib: soak.max_growth_kib, grew }.into());
    }
    println!(
        "soak: the resident set (less JIT code) is flat within {} KiB in both phases",
        soak.max_growth_kib
    );
    Ok(())
}

/// Runs `step` `count` times, reading the resident set after a tenth of them (at least one)
/// and at the end, and printing it at every tenth.
fn phase(name: &str, count: usize, mut step: impl FnMut() -> Result<()>) -> Result<Growth> {
    let warm_at = (count / 10).clamp(1, count.max(1));
    let mut warm = resident()?;
    for i in 1..=count {
        step()?;
        if i == warm_at {
            warm = resident()?;
        }
        if i % warm_at == 0 || i == count {
            let now = resident()?;
            println!(
                "  {name} {i:>6}: resident {} KiB, of which JIT code {} KiB; the rest {:+} KiB since {name} {warm_at}",
                now.total,
                now.jit_code,
                now.bounded() - warm.bounded()
            );
        }
    }
    let growth = Growth { warm, end: resident()? };
    let steps = count.saturating_sub(warm_at).max(1) as f64;
    println!(
        "  {name}: {:+} KiB after the warm-up ({:.0} bytes per step), and {:+} KiB of JIT code ({:.0} bytes per step)",
        growth.kib(),
        growth.kib() as f64 * 1024.0 / steps,
        growth.jit_kib(),
        growth.jit_kib() as f64 * 1024.0 / steps
    );
    Ok(growth)
}

/// This process's resident set from `/proc/self/smaps`: the sum of every mapping's `Rss`, and
/// that of the anonymous executable ones.
fn resident() -> Result<Resident> {
    let smaps = std::fs::read_to_string("/proc/self/smaps").map_err(|e| Error::io("/proc/self/smaps", e))?;
    let (mut total, mut jit_code, mut anonymous_code) = (0, 0, false);
    for line in smaps.lines() {
        let mut fields = line.split_whitespace();
        let first = fields.next().unwrap_or("");
        if first == "Rss:" {
            let kib: u64 = fields.next().and_then(|v| v.parse().ok()).unwrap_or(0);
            total += kib;
            if anonymous_code {
                jit_code += kib;
            }
        } else if !first.ends_with(':') && first.contains('-') {
            // A mapping's header: range, permissions, offset, device, inode[, path].
            let permissions = fields.next().unwrap_or("");
            let path = fields.nth(3);
            anonymous_code = permissions.contains('x') && path.is_none();
        }
    }
    if total == 0 {
        return Err(BenchError::NoResidentSet.into());
    }
    Ok(Resident { total, jit_code })
}
