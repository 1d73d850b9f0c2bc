//! The run's progress bar, shown only for runs longer than a second.

use std::time::Instant;

/// A progress bar that appears only for runs longer than a second.
pub(super) struct RunBar {
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    total: u64,
    label: String,
    enabled: bool,
}

impl RunBar {
    pub(super) fn new(enabled: bool, total: u64, label: &str) -> RunBar {
        RunBar {
            bar: None,
            started: Instant::now(),
            total,
            label: label.into(),
            enabled,
        }
    }

    pub(super) fn tick(&mut self, k: u64) {
        if !self.enabled || !k.is_multiple_of(1000) {
            return;
        }
        match &self.bar {
            Some(b) => b.set_position(k),
            None if self.started.elapsed().as_secs_f64() > 1.0 => {
                let style = indicatif::ProgressStyle::with_template(
                    "{msg} [{bar:40}] {percent}% eta {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
                let b = indicatif::ProgressBar::new(self.total)
                    .with_message(self.label.clone())
                    .with_style(style);
                b.set_position(k);
                self.bar = Some(b);
            }
            None => {}
        }
    }

    pub(super) fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
