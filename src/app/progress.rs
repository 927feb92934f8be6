//! Progress of a job on stderr: a bar (frames done / total, images per second, time left) when
//! stderr is a terminal, one plain line per tenth of the job otherwise, nothing with --quiet.

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use vkshade::job::Event;

/// What is shown.
pub struct Progress {
    bar: Option<ProgressBar>,
    plain: bool,
    total: usize,
    done: usize,
    started: Instant,
}

impl Progress {
    /// Progress for a run; `quiet` shows nothing.
    pub fn new(quiet: bool) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        Progress { bar: None, plain: !quiet && !terminal, total: 0, done: 0, started: Instant::now() }
            .with_bar(!quiet && terminal)
    }

    fn with_bar(mut self, bar: bool) -> Progress {
        if bar {
            let style = ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {rate}  eta {eta}")
                .expect("a valid template")
                .with_key("rate", |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = write!(w, "{:.1} images/s", state.per_sec());
                });
            self.bar = Some(ProgressBar::hidden().with_style(style));
        }
        self
    }

    /// Takes one event of the run.
    pub fn event(&mut self, event: &Event) {
        match event {
            Event::Started { total, skipped } => {
                self.total = *total;
                self.started = Instant::now();
                if let Some(bar) = &self.bar {
                    bar.set_length(*total as u64);
                    bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                }
                if (self.plain || self.bar.is_some()) && *skipped > 0 {
                    eprintln!("vkshade: {skipped} frame(s) already done, {total} to render");
                }
            }
            Event::Written { .. } => {
                self.done += 1;
                if let Some(bar) = &self.bar {
                    bar.inc(1);
                } else if self.plain {
                    let step = self.total.div_ceil(10).max(1);
                    if self.done % step == 0 || self.done == self.total {
                        let elapsed = self.started.elapsed().as_secs_f64();
                        let rate = self.done as f64 / elapsed.max(1e-9);
                        let left = (self.total - self.done) as f64 / rate.max(1e-9);
                        eprintln!(
                            "vkshade: {}/{} frames, {rate:.1} images/s, {left:.0} s left",
                            self.done, self.total
                        );
                    }
                }
            }
            _ => {}
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
