//! Takagi–Sugeno fuzzy state observers (§2.3 and §3.4; eqs 6–7, 25–28), in two pieces:
//!
//! * [`ts`]: the paper's observer in general form ([`TsObserver`], and [`TsPlant`] to
//!   simulate the same rule base), for any fixed state, input and output sizes and a state
//!   delay, discretised by the Cauchy (variation-of-constants) formula. The paper's own
//!   two-rule 2×2 example (§4.1) runs on it in the tests.
//! * [`auv`]: the fuzzy state observer that feeds FMFAPC on the AUV ([`AuvObserver`]) and
//!   its settings ([`ObserverConfig`]).
//! * [`lmi`]: its gains from Theorem 2's LMIs (eqs 31, 33), solved and verified
//!   ([`LmiDesign`]).
//!
//! Both are re-exported here, so `core::observer::AuvObserver` and the like name them.

pub mod auv;
pub mod lmi;
pub mod ts;

pub use auv::{
    AuvEstimate, AuvObserver, BlendedModel, ObserverConfig, ObserverGains, ObserverModel, AUV_RULES,
};
pub use lmi::{ErrorMatrix, LmiDesign};
pub use ts::{discretize, normalised_weights, rule_weights, Gaussian, TsObserver, TsPlant, TsRule};
