//! Error responses that many routes share, declared once for the OpenAPI document: a route
//! lists its own successes and the failures only it has, and names these for the rest.

use homeward_wire::{ApiError, JobProgress};
use utoipa::{IntoParams, IntoResponses};

/// Every route that changes something is behind the token.
#[derive(IntoResponses)]
#[response(status = 401, description = "Missing or wrong token")]
pub struct Unauthorized(#[allow(dead_code)] ApiError);

/// The flight in the path is not in the store (or is hidden).
#[derive(IntoResponses)]
#[response(status = 404, description = "No such flight")]
pub struct NoFlight(#[allow(dead_code)] ApiError);

/// Planner computations are bounded: two at once, answered within their time limit.
#[derive(IntoResponses)]
#[response(
    status = 503,
    description = "Planner busy, or the computation did not finish in time"
)]
pub struct PlannerBusy(#[allow(dead_code)] ApiError);

/// A scenario that does not parse or check; the message names the field or line.
#[derive(IntoResponses)]
#[response(
    status = 400,
    description = "Bad scenario (the message names the field or line)"
)]
pub struct BadScenario(#[allow(dead_code)] ApiError);

/// A job route answers at once with the job's first progress; the rest comes over the live
/// WebSocket.
#[derive(IntoResponses)]
#[response(status = 202, description = "Started")]
pub struct JobStarted(#[allow(dead_code)] JobProgress);

/// The job table is full (`jobs::MAX_RUNNING`).
#[derive(IntoResponses)]
#[response(status = 503, description = "Too many jobs running")]
pub struct JobsBusy(#[allow(dead_code)] ApiError);

/// A read of the flight store waits its turn at the read connections; past the queue's
/// length or its wait it is answered at once (`read_gate`).
#[derive(IntoResponses)]
#[response(
    status = 503,
    description = "Too many reads waiting for the store: try again after the Retry-After seconds"
)]
pub struct ReadsBusy(#[allow(dead_code)] ApiError);

/// The flight id in a `/flights/{id}/…` path.
#[derive(IntoParams)]
#[into_params(parameter_in = Path)]
#[allow(dead_code)]
pub struct FlightId {
    /// Flight id
    id: i64,
}
