//! `GET /api/openapi.json`: the OpenAPI 3.1 description of every `/api` endpoint, so that
//! other tools can call the ground station without reading its source. Generated (utoipa)
//! from each handler's `#[utoipa::path]` and the wire types' schemas as the routers are built,
//! so a route cannot be served undocumented or documented with another shape.

use std::sync::Arc;

use axum::extract::State;
use utoipa::openapi::path::Operation;
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme};
use utoipa::{IntoResponses, Modify, OpenApi};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::extract::Json;
use super::AppState;

/// The document's fixed parts; the paths and schemas come from the routers.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "Homeward ground station API",
        description = "Flights, tracks, exports, replay, mission upload and the live WebSocket of the Homeward ground station. \
            SI units, times in Unix milliseconds UTC. Errors are JSON {status, message}. Requests that change data need \
            `Authorization: Bearer <token>` (the token file in the data folder); read-only requests need none."
    ),
    servers((url = "/")),
    tags((name = "flights"), (name = "exports"), (name = "replay"), (name = "mission"),
         (name = "planning"), (name = "live"), (name = "system")),
    modifiers(&TokenScheme)
)]
pub struct ApiDoc;

/// The bearer token the mutating operations name as `security: [{token: []}]`.
struct TokenScheme;

impl Modify for TokenScheme {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "token",
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some("The token in the data folder's `token` file"))
                    .build(),
            ),
        );
    }
}

/// Every operation of a router's document, to add what one of its layers does to each.
fn operations(router: &mut OpenApiRouter<AppState>) -> impl Iterator<Item = &mut Operation> {
    router
        .get_openapi_mut()
        .paths
        .paths
        .values_mut()
        .flat_map(|item| {
            [
                &mut item.get,
                &mut item.put,
                &mut item.post,
                &mut item.delete,
                &mut item.patch,
            ]
            .into_iter()
            .flatten()
        })
}

/// Documents what the token layer does to every route of `writes`: each operation names the
/// token as its security and may answer 401. Written here once, not on each handler.
pub fn token_required(mut writes: OpenApiRouter<AppState>) -> OpenApiRouter<AppState> {
    let unauthorized = <super::responses::Unauthorized as IntoResponses>::responses();
    for op in operations(&mut writes) {
        op.security
            .get_or_insert_with(Vec::new)
            .push(SecurityRequirement::new("token", Vec::<String>::new()));
        op.responses.responses.extend(unauthorized.clone());
    }
    writes
}

/// Documents what the read gate ([`super::read_gate`]) does to every route of `reads`: each
/// may answer 503 with Retry-After when too many reads wait for the store.
pub fn read_turns(mut reads: OpenApiRouter<AppState>) -> OpenApiRouter<AppState> {
    let busy = <super::responses::ReadsBusy as IntoResponses>::responses();
    for op in operations(&mut reads) {
        op.responses.responses.extend(busy.clone());
    }
    reads
}

/// The generated document, kept in the state once the routers are built.
#[derive(Clone, Default)]
pub struct Document(pub Arc<utoipa::openapi::OpenApi>);

pub fn reads() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(document))
}

/// This document
#[utoipa::path(get, path = "/openapi.json", tag = "system",
    responses((status = 200, description = "OpenAPI 3.1", body = Object)))]
async fn document(State(doc): State<Document>) -> Json<utoipa::openapi::OpenApi> {
    Json(doc.0.as_ref().clone())
}
