//! `W0017` after a run: the user chose DOPRI5, an explicit method, (in the
//! model's `sim` block or with `--solver`) and the run found the model
//! stiff: its steps were held back by stability, not accuracy (Hairer's
//! test), or it stepped from one switching event to the next. The warning
//! names the state that carried the stiffness and suggests `auto` or a
//! stiff method; `auto` itself switches instead of warning.

use super::plan::Plan;
use crate::diagnostics::{codes, number, Diagnostic};
use crate::equations::Equations;
use crate::runtime::solver::Method;

/// The warning for a run of `plan` found stiff at `stiff` (the time and the
/// state, `Integrator::stiff_found`) after `steps` accepted steps in all,
/// when the user chose its method.
pub fn stiffness_warning(
    eqs: &Equations,
    plan: &Plan,
    stiff: Option<(f64, usize)>,
    steps: usize,
) -> Option<Diagnostic> {
    let (t, i) = stiff?;
    if plan.method != Method::Dopri5 {
        return None;
    }
    let state = eqs.states.get(i)?;
    let name = Method::Dopri5.name();
    let (chosen, auto, stiff_one) = match plan.method_span {
        Some(_) => (
            format!("`solver = {name}`"),
            "`solver = auto` (or no `solver`)".to_string(),
            "`solver = radau5`".to_string(),
        ),
        None => (
            format!("`--solver {name}`"),
            "`--solver auto`".to_string(),
            "`--solver radau5`".to_string(),
        ),
    };
    let d = Diagnostic::warning(
        codes::STIFF_EXPLICIT,
        format!(
            "the model is stiff for {chosen}: from t = {} its steps were held back by stability, not accuracy",
            number(t)
        ),
    );
    let on_state = format!("the stiffness is in this state, `{}`", state.name);
    let d = match plan.method_span {
        Some(span) => d
            .with_primary(span, "an explicit method, chosen here")
            .with_secondary(state.span, on_state),
        None => d.with_primary(state.span, on_state),
    };
    Some(
        d.with_note(format!(
            "{name} is explicit: a fast decaying mode holds its step under about 3.3 over the mode's rate, however slowly the solution moves; its stiffness test found 15 steps in a row at that limit (or steps from one switch to the next), and the run took {steps} steps"
        ))
        .with_help(format!(
            "{auto} switches to a stiff method when the run becomes stiff; or choose one: {stiff_one}"
        )),
    )
}
