//! The control centre's HTTP side: the fleet page, its live event stream and the JSON API.
//!
//! How it fits: [`centre`](super::centre) calls [`serve`] with the shared
//! [`View`]; the routes only read it. `GET /` is one self-contained page (`fleet_page.html`,
//! inline CSS and JS) that loads `/api/summary`, follows `GET /events` (server-sent events, one
//! `summary` event per published summary, the same JSON as `/api/summary`) and draws a car's
//! `GET /api/cars/<line>/<car_id>/history`. The JSON is the messages' own fields (serde of
//! `FleetSummary`, `FleetCar`; times as `{sec, nanosec}`, NaN as `null`); km/h appears only
//! on the page (the conversion factor is [`KMH_PER_M_PER_S`], written into the page here).

use std::convert::Infallible;
use std::net::SocketAddr;
use std::sync::Arc;

use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use futures::Stream;
use thiserror::Error;
use tokio::sync::oneshot;

use super::keys::Car;
use super::view::{now_ns, View};
use crate::units::KMH_PER_M_PER_S;

const PAGE: &str = include_str!("fleet_page.html");

/// Where the page takes the speed factor from.
const KMH_MARK: &str = "__KMH_PER_M_PER_S__";

/// The HTTP address could not be bound.
#[derive(Debug, Error)]
#[error("--http {addr}: {source}")]
pub struct WebError {
    /// The address.
    pub addr: SocketAddr,
    /// The OS error.
    pub source: std::io::Error,
}

/// Binds `addr` and serves the routes until the returned sender fires or is dropped; returns
/// the bound address (the chosen port when `addr` has port 0).
pub async fn serve(
    addr: SocketAddr,
    view: Arc<View>,
) -> Result<(SocketAddr, oneshot::Sender<()>), WebError> {
    let listener = tokio::net::TcpListener::bind(addr)
        .await
        .map_err(|source| WebError { addr, source })?;
    let bound = listener
        .local_addr()
        .map_err(|source| WebError { addr, source })?;
    let (stop, stopped) = oneshot::channel::<()>();
    let server = axum::serve(listener, router(view)).with_graceful_shutdown(async move {
        let _ = stopped.await;
    });
    tokio::spawn(async move {
        if let Err(e) = server.await {
            eprintln!("fleet: HTTP server on {bound} failed: {e}");
        }
    });
    Ok((bound, stop))
}

/// The routes.
pub fn router(view: Arc<View>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/events", get(events))
        .route("/api/summary", get(summary))
        .route("/api/cars", get(cars))
        .route("/api/cars/{line}/{car_id}/history", get(history))
        .route("/api/refused", get(refused))
        .with_state(view)
}

async fn page() -> Html<String> {
    Html(PAGE.replace(KMH_MARK, &KMH_PER_M_PER_S.to_string()))
}

async fn summary(State(view): State<Arc<View>>) -> Response {
    Json(view.summary.borrow().as_ref().clone()).into_response()
}

async fn cars(State(view): State<Arc<View>>) -> Response {
    Json(view.summary.borrow().cars.clone()).into_response()
}

/// What the centre refused, per car (docs/fleet.md, "What the centre accepts").
async fn refused(State(view): State<Arc<View>>) -> Response {
    let refusals = view.fleet().refusals();
    Json(refusals).into_response()
}

async fn history(
    State(view): State<Arc<View>>,
    Path((line, car_id)): Path<(String, String)>,
) -> Response {
    let car = match Car::new(&line, &car_id) {
        Ok(car) => car,
        Err(e) => return (StatusCode::BAD_REQUEST, e.to_string()).into_response(),
    };
    match view.fleet().history(&car, now_ns()) {
        Some(points) => Json(points).into_response(),
        None => (StatusCode::NOT_FOUND, format!("no car {car} has been seen")).into_response(),
    }
}

/// One `summary` event now, then one per new summary; ends when the centre stops.
async fn events(
    State(view): State<Arc<View>>,
) -> Sse<impl Stream<Item = Result<Event, Infallible>>> {
    let stream =
        futures::stream::unfold((view.summary.clone(), true), |(mut rx, first)| async move {
            if !first {
                rx.changed().await.ok()?;
            }
            let summary = rx.borrow_and_update().clone();
            let event = Event::default()
                .event("summary")
                .json_data(summary.as_ref())
                .ok()?;
            Some((Ok(event), (rx, false)))
        });
    Sse::new(stream).keep_alive(KeepAlive::default())
}
