//! No leak over a long job (issue 7): 1,000 frames in one process through `job::run`, with the
//! validation layer on, and the resident set after the last frame within 5% of what it was
//! after frame 100 (by then the frame slots, the encoders' threads and the allocator's blocks
//! exist, so whatever grows later grows per frame). Small frames, no files: what is measured
//! is what each frame leaves behind, not the encoding.

mod common;

use vkshade::job::OrbitSpec;
use vkshade::job::{self, Event, JobSource, RunOptions, ViewsSpec};

const FRAMES: usize = 1000;
/// Where the resident set is first read: after the warm-up frames.
const WARM: usize = 100;
/// Allowed growth from frame `WARM` to frame `FRAMES` (issue 7: "RSS flat within 5%"). The set
/// is about 110 MiB (most of it the validation layer and the driver), so 5% is about 6 KiB per
/// frame over the 900 frames: a leaked `RenderedFrame` (its slot: target, readback, view buffer,
/// command buffer) grew it 59% when planted, a leaked copy of the 12 KiB of pixels 9%.
const MAX_GROWTH: f64 = 0.05;

/// This process's resident set, in pages (`/proc/self/statm`, second field).
fn resident_pages() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    statm.split_whitespace().nth(1).and_then(|p| p.parse().ok()).expect("statm: size resident ...")
}

#[test]
fn a_thousand_frame_job_keeps_its_resident_set_flat() {
    let source = JobSource {
        input: Some("sphere".into()),
        size: Some((64, 48)),
        views: Some(ViewsSpec {
            orbit: Some(OrbitSpec { count: FRAMES, ..OrbitSpec::default() }),
            ..ViewsSpec::default()
        }),
        path: None,
        default_path: None,
        ..JobSource::default()
    };
    let job = job::load(&source).expect("the soak job loads");
    assert_eq!(job.frame_count(), FRAMES);
    assert!(job.outputs.path.is_none(), "no files: the pixels go to the callback only");
    common::with_renderer(|renderer| {
        let (mut rendered, mut written) = (0, 0);
        let (mut at_warm, mut at_end) = (0, 0);
        let summary = job::run(renderer, &job, &RunOptions::default(), &mut |event| match event {
            Event::Rendered { pixels, .. } => {
                assert!(pixels.bytes.iter().any(|&b| b != 0), "the sphere is drawn");
                rendered += 1;
            }
            Event::Written { .. } => {
                written += 1;
                if written == WARM {
                    at_warm = resident_pages();
                } else if written == FRAMES {
                    at_end = resident_pages();
                }
            }
            _ => {}
        })
        .expect("the soak job runs");
        assert_eq!((summary.written, rendered), (FRAMES, FRAMES), "{:?}", summary.failed);
        let growth = at_end as f64 / at_warm as f64 - 1.0;
        eprintln!("resident set: {at_warm} pages after frame {WARM}, {at_end} after frame {FRAMES}");
        assert!(
            growth <= MAX_GROWTH,
            "the resident set grew {:.1}% from frame {WARM} to frame {FRAMES} ({at_warm} to {at_end} pages): \
             something is kept per frame",
            growth * 1e2
        );
    });
}
