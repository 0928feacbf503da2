//! Issue 13: every built-in lesson's config runs, and every answer is written from that run's
//! numbers (no placeholder left, no canned text: another run gives another answer).

use auvlab::core::sim::Simulation;
use auvlab::lessons;

#[test]
fn every_lesson_runs_and_answers_from_its_own_numbers() {
    let all = lessons::built_in().unwrap();
    assert!(all.len() >= 8);
    for (i, l) in all.iter().enumerate() {
        assert_eq!(l.id as usize, i + 1, "lessons are numbered in order");
        let cfg = l.config().unwrap();
        let r = Simulation::new(&cfg).unwrap().run();
        let answer = l.answer(&r).unwrap();
        assert!(!answer.contains('{') && !answer.contains('}'), "{answer}");
        assert!(
            answer.chars().any(|c| c.is_ascii_digit()),
            "lesson {}: {answer}",
            l.id
        );
        assert!(
            !answer.contains("NaN") && !answer.contains("inf"),
            "{answer}"
        );
        // The same template on a different run says something else.
        let mut other = cfg.clone();
        other.controllers.lambda *= 2.0;
        other.current.speed *= 0.5;
        let r2 = Simulation::new(&other).unwrap().run();
        assert_ne!(
            l.answer(&r2).unwrap(),
            answer,
            "lesson {}: canned answer",
            l.id
        );
    }
}
