//! A crowd on the page (issue 25): several users walking the page's scenario at once, in one
//! room or in separate rooms, with moving obstacles (`rdw_core::sim::crowd::CrowdJourney`,
//! built by `Registry::crowd` when `Scenario::is_crowd`). Each user keeps the lane's
//! [`History`] (trails, reset marks, gains, trace), so the counters, plots and views read a
//! user as they read a lane; the crowd adds its figures (`CrowdSummary`: resets by cause,
//! fairness) and the moving obstacles' outlines where they are.

use crate::lane::{History, LaneView};
use rdw_core::sim::crowd::{CrowdJourney, CrowdObserver, CrowdSummary};
use rdw_core::{Observer, Registry, ResetEvent, Scenario, StepEvent};
use serde::Serialize;

/// The crowd's walk: the journey, one history per user, and the first error (the walk stops
/// there, as a lane's does).
pub struct CrowdRun {
    pub journey: CrowdJourney,
    pub histories: Vec<History>,
    pub error: Option<String>,
}

/// Hands each user's events to that user's history.
struct Histories<'a>(&'a mut [History]);

impl CrowdObserver for Histories<'_> {
    fn on_reset(&mut self, user: usize, e: &ResetEvent) {
        if let Some(h) = self.0.get_mut(user) {
            h.on_reset(e);
        }
    }
    fn on_step(&mut self, user: usize, e: &StepEvent) {
        if let Some(h) = self.0.get_mut(user) {
            h.on_step(e);
        }
    }
}

/// A moving obstacle as the views and the page see it: its outline where it is now.
#[derive(Serialize)]
pub struct MoverNow {
    pub pos: [f32; 2],
    pub outline: Vec<[f32; 2]>,
    /// The room it moves in (0: `[room]`).
    pub space: usize,
}

/// What the page shows of a crowd each frame (`Playground::crowd`).
#[derive(Serialize)]
pub struct CrowdStats {
    /// Cycles walked (each user one step per cycle).
    pub cycles: u64,
    pub separate: bool,
    /// Each user's room.
    pub rooms: Vec<usize>,
    pub summary: CrowdSummary,
    pub movers: Vec<MoverNow>,
    pub error: Option<String>,
}

impl CrowdRun {
    /// The crowd of scenario `s` (which must be one, `Scenario::is_crowd`); `trail` points
    /// kept per trail.
    pub fn new(reg: &Registry, s: &Scenario, trail: usize) -> Result<CrowdRun, rdw_core::Error> {
        let journey = reg.crowd(s)?;
        let histories = journey
            .crowd
            .users()
            .iter()
            .map(|sim| History::new(sim, trail))
            .collect();
        Ok(CrowdRun {
            journey,
            histories,
            error: None,
        })
    }

    pub fn len(&self) -> usize {
        self.histories.len()
    }
    pub fn is_empty(&self) -> bool {
        self.histories.is_empty()
    }

    /// Walks `n` cycles (whatever the stop rule: the page walks on, as a lane does); stops at
    /// the first error, which it keeps.
    pub fn advance(&mut self, n: u32, trail: usize) {
        for h in &mut self.histories {
            h.set_trail(trail);
        }
        if self.error.is_none() {
            let mut obs = Histories(&mut self.histories);
            for _ in 0..n {
                if let Err(e) = self.journey.step(&mut obs) {
                    self.error = Some(e.to_string());
                    break;
                }
            }
        }
        for h in &mut self.histories {
            h.trim();
        }
    }

    /// User `i` as a lane: its simulation, history, label ("user 2: ...") and progress.
    pub fn view(&self, i: usize) -> Option<LaneView<'_>> {
        let history = self.histories.get(i)?;
        let sim = self.journey.crowd.user(i);
        let label = self
            .journey
            .controllers
            .get(i)
            .map(|c| c.label())
            .unwrap_or_default();
        Some(LaneView {
            sim,
            history,
            error: self.error.as_ref(),
            label: format!("user {}: {label}", i + 1),
            progress: self.journey.stop.progress(sim.metrics()),
        })
    }

    /// The crowd's figures and the moving obstacles where they are.
    pub fn stats(&self) -> CrowdStats {
        let c = &self.journey.crowd;
        CrowdStats {
            cycles: c.cycles(),
            separate: c.separate(),
            rooms: (0..c.len()).map(|i| c.room_of(i)).collect(),
            summary: c.summary(),
            movers: self.movers(),
            error: self.error.clone(),
        }
    }

    /// The moving obstacles' outlines where they are (absolute corners).
    pub fn movers(&self) -> Vec<MoverNow> {
        self.journey
            .crowd
            .movers()
            .iter()
            .map(|m| MoverNow {
                pos: [m.pos.x, m.pos.y],
                outline: m
                    .spec
                    .outline()
                    .iter()
                    .map(|v| [m.pos.x + v.x, m.pos.y + v.y])
                    .collect(),
                space: m.spec.space,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rdw_core::scenario::{MovingSpec, UserStart};

    fn crowd_scenario() -> Scenario {
        let mut s = Scenario::default();
        s.crowd.count = 4;
        s.obstacles.moving = vec![MovingSpec {
            path: vec![[-3.0, 2.0], [3.0, 2.0]],
            speed: 0.3,
            radius: Some(0.3),
            polygon: None,
            at_end: Default::default(),
            space: 0,
        }];
        s
    }

    #[test]
    fn the_crowd_walks_as_the_core_does_and_keeps_a_history_per_user() {
        let reg = crate::assets::registry();
        let s = crowd_scenario();
        let mut run = CrowdRun::new(&reg, &s, 10_000).unwrap();
        assert_eq!(run.len(), 4);
        run.advance(700, 10_000);
        run.advance(800, 10_000);
        let mut core = reg.crowd(&s).unwrap();
        for _ in 0..1500 {
            core.step(&mut ()).unwrap();
        }
        assert_eq!(run.stats().summary, core.crowd.summary());
        assert!(run.stats().summary.resets > 0);
        for i in 0..4 {
            let v = run.view(i).unwrap();
            assert_eq!(v.stats().steps, 1500);
            assert_eq!(v.history.phys.len(), 1501);
            assert_eq!(
                v.history.reset_marks.len() as u64,
                core.crowd.user(i).summary().resets
            );
        }
        assert_eq!(run.movers().len(), 1);
        assert_eq!(run.movers()[0].outline.len(), 16);
    }

    #[test]
    fn the_room_file_carries_the_crowd_and_reads_back_to_it() {
        let mut s = crowd_scenario();
        s.users = vec![
            UserStart {
                x: -2.0,
                z: -2.0,
                heading: 45.0,
                space: 0,
            },
            UserStart {
                x: 2.0,
                z: 2.0,
                heading: 225.0,
                space: 0,
            },
        ];
        let text = s.room_file().unwrap();
        assert!(text.contains("[[users]]"), "{text}");
        assert!(text.contains("[[obstacles.moving]]"), "{text}");
        assert!(text.contains("speed = 0.3\n"), "{text}");
        let back = Scenario::default().with_room_file(&text).unwrap();
        assert_eq!(back.users, s.users);
        assert_eq!(back.crowd, s.crowd);
        assert_eq!(back.obstacles.moving, s.obstacles.moving);
        // One user and no crowd: the plain room file, no crowd key.
        let plain = Scenario::default().room_file().unwrap();
        assert!(
            !plain.contains("users") && !plain.contains("crowd"),
            "{plain}"
        );
    }
}
