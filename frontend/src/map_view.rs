//! The Leaflet map: background (the offline base map, tiles), one layer group per
//! toggleable layer, the draggable launch and target markers, the live tracks with their
//! positions, the predicted landing and the chase car.
//!
//! Every drawn element carries an `hw-…` class so the browser tests (and CSS) can find it,
//! and a tooltip saying what it is.

use std::collections::HashMap;

use homeward_wire::{Fix, GeoPoint, LivePrediction, RegionKind};
use leaflet::{
    CircleMarker, DragEvents, LatLng, LayerGroup, Map, MapOptions, Marker, MarkerOptions, Polygon,
    Polyline, PolylineOptions, TileLayer, TileLayerOptions,
};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::HtmlElement;

use crate::decimate::track_for_display;
use crate::geojson::polygon_rings;
use crate::plan::{PathPoint, PlanView};
use crate::tiles::{TileSource, OFFLINE_TEMPLATE, TRANSPARENT_PIXEL};
use crate::units::{self, Units};

/// Where the map looks before anything is drawn (the EOSS launch site, Colorado).
const START_VIEW: (f64, f64, f64) = (39.62, -104.04, 12.0);

/// Shortest interval between replans while the target or launch is being dragged, ms.
const DRAG_REPLAN_MS: f64 = 100.0;

/// Zoom at which a newly shown flight is followed (~30 m per pixel).
const FOLLOW_ZOOM: f64 = 12.0;

/// Most points a live track is drawn with; longer tracks are decimated.
pub const MAX_TRACK_POINTS: usize = 4000;

#[wasm_bindgen]
extern "C" {
    /// `L.divIcon` (the crate binds its constructor to `L.Icon`, which needs an image).
    #[wasm_bindgen(js_namespace = L, js_name = divIcon)]
    fn div_icon(options: &JsValue) -> leaflet::Icon;
}

/// The map's toggleable layers, in legend order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LayerId {
    Ascent,
    FreeFall,
    Landing,
    Corridors,
    Waypoints,
    Unguided,
    Live,
    LivePrediction,
    MonteCarlo,
}

/// The colours shapes are drawn in; the legend shows the same ones.
pub mod colour {
    pub const ASCENT: &str = "#1f77b4";
    pub const BURST: &str = "#ff7f0e";
    pub const FREE_FALL: &str = "#9467bd";
    pub const LANDING: &str = "#2ca02c";
    pub const WAYPOINTS: &str = "#e377c2";
    pub const UNGUIDED: &str = "#7f7f7f";
    pub const TRACKER: &str = "#d62728";
    pub const AUTOPILOT: &str = "#17becf";
    pub const CHASE: &str = "#333333";
    /// Payloads (APRS callsigns, UKHAS payloads, sondes), one each in the order drawn.
    pub const PAYLOADS: [&str; 6] = [
        "#6a3d9a", "#ff7f00", "#1b9e77", "#e7298a", "#a6761d", "#1f78b4",
    ];
    pub const LIVE_LANDING: &str = "#8c564b";
    pub const LIVE_RELEASE: &str = "#ff9896";
    pub const SCATTER: &str = "#bcbd22";
}

/// Legend entry: layer, label, the swatch colours of what the layer draws.
pub const LEGEND: [(LayerId, &str, &[&str]); 9] = [
    (
        LayerId::Ascent,
        "Ascent and burst",
        &[colour::ASCENT, colour::BURST],
    ),
    (
        LayerId::FreeFall,
        "Free fall and deployment",
        &[colour::FREE_FALL],
    ),
    (
        LayerId::Landing,
        "Landing regions: nominal (dashed), robust (filled)",
        &[colour::LANDING],
    ),
    (
        LayerId::Corridors,
        "Corridors by altitude (top red, bottom green)",
        &["hsl(0, 80%, 45%)", "hsl(120, 80%, 45%)"],
    ),
    (
        LayerId::Waypoints,
        "Waypoints and guided path",
        &[colour::WAYPOINTS],
    ),
    (
        LayerId::Unguided,
        "Unguided parachute landing",
        &[colour::UNGUIDED],
    ),
    (
        LayerId::Live,
        "Live tracks: tracker, autopilot, chase car, payloads",
        &[
            colour::TRACKER,
            colour::AUTOPILOT,
            colour::CHASE,
            colour::PAYLOADS[0],
            colour::PAYLOADS[1],
        ],
    ),
    (
        LayerId::LivePrediction,
        "Live landing, and if released now",
        &[colour::LIVE_LANDING, colour::LIVE_RELEASE],
    ),
    (
        LayerId::MonteCarlo,
        "Monte Carlo landings",
        &[colour::SCATTER],
    ),
];

/// What "nominal" and "robust" mean, for the legend.
pub const REGIONS_NOTE: &str =
    "Nominal: reachable if the forecast winds and the canopy are exactly as \
    planned. Robust: reachable under every wind and airspeed error of the uncertainty set, \
    with the safety margin; plan on the robust one.";

/// A Leaflet method by name, called with `args` (for the few the crate does not bind).
fn call(target: &JsValue, method: &str, args: &[&JsValue]) -> Option<JsValue> {
    let f = js_sys::Reflect::get(target, &method.into())
        .ok()?
        .dyn_into::<js_sys::Function>()
        .ok()?;
    let a: js_sys::Array = args.iter().map(|v| (*v).clone()).collect();
    f.apply(target, &a).ok()
}

/// Gives a shape its hover tooltip (what it is, altitude, time).
fn tip(layer: &JsValue, text: &str) {
    let o = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&o, &"sticky".into(), &true.into());
    call(layer, "bindTooltip", &[&text.into(), &o]);
}

/// Corridor colour by altitude: red at the top of the descent to green at the bottom
/// (hue 0° → 120°), so stacked corridors read as a funnel.
pub fn altitude_colour(alt_m: f64, low_m: f64, high_m: f64) -> String {
    let f = if high_m > low_m {
        ((alt_m - low_m) / (high_m - low_m)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    format!("hsl({:.0}, 80%, 45%)", 120.0 * (1.0 - f))
}

fn ll(lat: f64, lon: f64) -> LatLng {
    LatLng::new(lat, lon)
}

fn path_latlngs(points: &[PathPoint]) -> js_sys::Array {
    points.iter().map(|p| ll(p.0, p.1)).collect()
}

fn line_opts(colour: &str, class: &str, weight: f64, dash: Option<&str>) -> PolylineOptions {
    let o = PolylineOptions::default();
    o.set_color(colour.into());
    o.set_weight(weight);
    o.set_class_name(class.into());
    if let Some(d) = dash {
        o.set_dash_array(d.into());
    }
    o
}

fn poly_opts(colour: &str, class: &str, fill_opacity: f64, dash: Option<&str>) -> PolylineOptions {
    let o = line_opts(colour, class, 1.5, dash);
    o.set_fill_color(colour.into());
    o.set_fill_opacity(fill_opacity);
    o
}

fn dot(at: &LatLng, colour: &str, class: &str, radius: f64) -> CircleMarker {
    let o = js_sys::Object::new();
    let set = |k: &str, v: JsValue| {
        let _ = js_sys::Reflect::set(&o, &k.into(), &v);
    };
    set("radius", radius.into());
    set("color", "#222".into());
    set("weight", 1.0.into());
    set("fillColor", colour.into());
    set("fillOpacity", 0.9.into());
    set("className", class.into());
    CircleMarker::new_with_options(at, &o)
}

fn div_marker(at: &LatLng, class: &str, draggable: bool, title: &str) -> Marker {
    html_marker(at, class, draggable, title, "")
}

/// A div marker with `html` inside its icon.
fn html_marker(at: &LatLng, class: &str, draggable: bool, title: &str, html: &str) -> Marker {
    let icon_opts = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&icon_opts, &"className".into(), &class.into());
    let _ = js_sys::Reflect::set(&icon_opts, &"html".into(), &html.into());
    let _ = js_sys::Reflect::set(
        &icon_opts,
        &"iconSize".into(),
        &js_sys::Array::of2(&18.into(), &18.into()),
    );
    let opts = MarkerOptions::default();
    opts.set_icon(div_icon(&icon_opts));
    opts.set_draggable(draggable);
    opts.set_title(title.into());
    Marker::new_with_options(at, &opts)
}

/// A live track: its polyline, current position, and the fixes it was drawn from.
struct LiveTrack {
    line: Polyline,
    position: Option<Marker>,
    fixes: Vec<Fix>,
    drawn: usize,
}

pub struct MapView {
    map: Map,
    groups: HashMap<LayerId, LayerGroup>,
    target: Marker,
    launch: Marker,
    live: HashMap<String, LiveTrack>,
    plan: Option<PlanView>,
    corridor_alt_m: Option<f64>,
    on_waypoint: std::rc::Rc<dyn Fn(usize, f64, f64)>,
    /// Keep the payload in the middle of the map.
    follow: bool,
    /// The source that is the payload: followed, its position written beside its marker.
    primary: String,
    /// The predicted landing: the plan's, moved to the live prediction's when there is one.
    landing: Marker,
    chase: Option<Marker>,
    /// Panels over the map, for framing: (top, left, bottom, right) px to keep clear.
    covered: std::rc::Rc<dyn Fn() -> (f64, f64, f64, f64)>,
    pub units: Units,
}

impl MapView {
    /// Creates the map with its background, an empty group per layer (all shown), and
    /// the launch and target markers; drags of these and of the waypoints are reported to
    /// the callbacks.
    pub fn new(
        el: &HtmlElement,
        tiles: &TileSource,
        on_target: impl Fn(f64, f64) + 'static,
        on_launch: impl Fn(f64, f64) + 'static,
        on_waypoint: impl Fn(usize, f64, f64) + 'static,
    ) -> Result<Self, JsValue> {
        let map = Map::new_with_element(el, &MapOptions::default())?;
        map.set_view(&ll(START_VIEW.0, START_VIEW.1), START_VIEW.2);
        // Above the tiles (200), below the shapes (400): the borders stay visible on tiles.
        let pane = map.create_pane_by_name(crate::basemap::PANE);
        let _ = pane.style().set_property("z-index", "250");
        let _ = pane.style().set_property("pointer-events", "none");
        crate::basemap::draw(map.clone());
        let template = match tiles {
            TileSource::Remote { template, .. } => Some(template.as_str()),
            TileSource::Offline => Some(OFFLINE_TEMPLATE),
            TileSource::BaseMap => None,
        };
        if let Some(t) = template {
            let o = TileLayerOptions::default();
            o.set_error_tile_url(TRANSPARENT_PIXEL.into());
            if let TileSource::Remote { attribution, .. } = tiles {
                o.set_attribution(attribution.clone());
            }
            TileLayer::new_options(t, &o).add_to(&map);
        }
        let mut groups = HashMap::new();
        for (id, _, _) in LEGEND {
            let g = LayerGroup::new();
            g.add_to(&map);
            groups.insert(id, g);
        }
        let target = div_marker(&ll(START_VIEW.0, START_VIEW.1), "hw-target", true, "target");
        let launch = div_marker(&ll(START_VIEW.0, START_VIEW.1), "hw-launch", true, "launch");
        // Above the waypoints, which crowd around the target near the end of the descent.
        target.set_z_index_offset(1000.0);
        launch.set_z_index_offset(1000.0);
        for (m, cb) in [
            (
                &target,
                std::rc::Rc::new(on_target) as std::rc::Rc<dyn Fn(f64, f64)>,
            ),
            (&launch, std::rc::Rc::new(on_launch)),
        ] {
            // Replanning takes milliseconds: report the position while dragging too
            // (at most every DRAG_REPLAN_MS), and always where the drag ends.
            let last_ms = std::rc::Rc::new(std::cell::Cell::new(f64::NEG_INFINITY));
            let (marker, during, at) = (m.clone(), cb.clone(), last_ms.clone());
            m.on_drag(Box::new(move |_| {
                let now = js_sys::Date::now();
                if now - at.get() >= DRAG_REPLAN_MS {
                    at.set(now);
                    let p = marker.get_lat_lng();
                    during(p.lat(), p.lng());
                }
            }));
            let marker = m.clone();
            m.on_drag_end(Box::new(move |_| {
                let p = marker.get_lat_lng();
                cb(p.lat(), p.lng());
            }));
            m.add_to(&map);
        }
        tip(
            &target,
            "Target: where the parafoil is steered to (drag to move)",
        );
        tip(&launch, "Launch site (drag to move)");
        let landing = div_marker(
            &ll(START_VIEW.0, START_VIEW.1),
            "hw-landing-marker",
            false,
            "predicted landing",
        );
        landing.add_to(&map);
        Ok(Self {
            map,
            groups,
            target,
            launch,
            live: HashMap::new(),
            plan: None,
            corridor_alt_m: None,
            on_waypoint: std::rc::Rc::new(on_waypoint),
            follow: false,
            primary: "tracker".into(),
            landing,
            chase: None,
            covered: std::rc::Rc::new(covered_by_panels),
            units: Units::Metric,
        })
    }

    /// Reports when the user drags the map (which ends following the payload).
    pub fn on_user_drag(&self, cb: impl Fn() + 'static) {
        let c = Closure::<dyn Fn(JsValue)>::new(move |_: JsValue| cb());
        call(&self.map, "on", &[&"dragstart".into(), c.as_ref()]);
        c.forget();
    }

    /// Follows the payload (centres on it now and on every new fix) or stops.
    pub fn set_follow(&mut self, follow: bool) {
        self.follow = follow;
        if follow {
            let last = self
                .live
                .get(&self.primary)
                .and_then(|t| t.fixes.last())
                .map(|f| ll(f.lat_deg, f.lon_deg));
            if let Some(at) = last {
                self.map.pan_to(&at);
            }
        }
    }

    /// Draws the chase car at (lat, lon), or removes it.
    pub fn set_chase(&mut self, at: Option<(f64, f64)>, text: &str) {
        match (at, &self.chase) {
            (Some((lat, lon)), Some(m)) => {
                m.set_lat_lng(&ll(lat, lon));
                call(m, "setTooltipContent", &[&text.into()]);
            }
            (Some((lat, lon)), None) => {
                let m = div_marker(&ll(lat, lon), "hw-chase", false, "chase car");
                m.set_z_index_offset(900.0);
                tip(&m, text);
                m.add_to(&self.map);
                self.chase = Some(m);
            }
            (None, Some(m)) => {
                m.remove();
                self.chase = None;
            }
            (None, None) => {}
        }
    }

    /// Reports map clicks (planning: set the launch or the target).
    pub fn on_click(&self, cb: impl Fn(f64, f64) + 'static) {
        self.map.on_mouse_click(Box::new(move |e| {
            let p = e.lat_lng();
            cb(p.lat(), p.lng());
        }));
    }

    pub fn set_visible(&self, id: LayerId, visible: bool) {
        let Some(g) = self.groups.get(&id) else {
            return;
        };
        let layer: &leaflet::Layer = g.unchecked_ref();
        match (visible, self.map.has_layer(layer)) {
            (true, false) => {
                self.map.add_layer(layer);
            }
            (false, true) => {
                self.map.remove_layer(layer);
            }
            _ => {}
        }
    }

    fn group(&self, id: LayerId) -> &LayerGroup {
        &self.groups[&id]
    }

    fn add(&self, id: LayerId, layer: &JsValue) {
        self.group(id).add_layer(layer.unchecked_ref());
    }

    /// Fits the view to the points in the part of the map no panel covers.
    fn fit(&self, pts: js_sys::Array) {
        if pts.length() < 2 {
            return;
        }
        let bounds = Polyline::new(&pts).get_bounds();
        let opts = js_sys::Object::new();
        let pad = |x: f64, y: f64| js_sys::Array::of2(&x.into(), &y.into());
        let (top, left, bottom, right) = (self.covered)();
        let _ = js_sys::Reflect::set(
            &opts,
            &"paddingTopLeft".into(),
            &pad(left + 20.0, top + 20.0),
        );
        let _ = js_sys::Reflect::set(
            &opts,
            &"paddingBottomRight".into(),
            &pad(right + 20.0, bottom + 20.0),
        );
        let fit = js_sys::Reflect::get(&self.map, &"fitBounds".into())
            .ok()
            .and_then(|f| f.dyn_into::<js_sys::Function>().ok());
        if let Some(f) = fit {
            let _ = f.call2(&self.map, &bounds, &opts);
        }
    }

    /// Frames the whole predicted flight and the target.
    pub fn fit_plan(&self) {
        let Some(p) = &self.plan else { return };
        self.fit(
            p.ascent
                .iter()
                .chain(&p.free_fall)
                .map(|q| ll(q.0, q.1))
                .chain(std::iter::once(ll(p.target.0, p.target.1)))
                .collect(),
        );
    }

    /// Frames the guided descent: deployment, corridors, guided path and target.
    pub fn fit_descent(&self) {
        let Some(p) = &self.plan else { return };
        self.fit(
            p.regions
                .iter()
                .filter(|r| r.kind == RegionKind::Corridor && !r.robust)
                .flat_map(|r| r.ring.iter().map(|q| ll(q.0, q.1)))
                .chain(p.guided.iter().map(|q| ll(q.0, q.1)))
                .chain(p.deployment.iter().map(|q| ll(q.0, q.1)))
                .chain(std::iter::once(ll(p.target.0, p.target.1)))
                .collect(),
        );
    }

    /// Redraws every plan layer from a freshly computed plan launching at `launch_ms`.
    pub fn set_plan(&mut self, plan: &PlanView, launch: (f64, f64), launch_ms: i64, u: Units) {
        self.units = u;
        let when = |s: Option<f64>| {
            s.map(|s| format!(", {}", units::clock_utc(launch_ms + (s * 1000.0) as i64)))
                .unwrap_or_default()
        };
        for id in [
            LayerId::Ascent,
            LayerId::FreeFall,
            LayerId::Landing,
            LayerId::Waypoints,
            LayerId::Unguided,
        ] {
            self.group(id).clear_layers();
        }
        self.target.set_lat_lng(&ll(plan.target.0, plan.target.1));
        self.launch.set_lat_lng(&ll(launch.0, launch.1));
        if plan.ascent.len() > 1 {
            let l = Polyline::new_with_options(
                &path_latlngs(&plan.ascent),
                &line_opts(colour::ASCENT, "hw-ascent", 3.0, None),
            );
            tip(&l, "Predicted ascent under the balloon");
            self.add(LayerId::Ascent, &l);
        }
        if let Some(b) = plan.burst {
            let d = dot(&ll(b.0, b.1), colour::BURST, "hw-burst", 8.0);
            tip(
                &d,
                &format!(
                    "Predicted burst at {}{}",
                    units::altitude(b.2, u),
                    when(plan.burst_s)
                ),
            );
            self.add(LayerId::Ascent, &d);
        }
        if plan.free_fall.len() > 1 {
            let l = Polyline::new_with_options(
                &path_latlngs(&plan.free_fall),
                &line_opts(colour::FREE_FALL, "hw-free-fall", 3.0, Some("6 4")),
            );
            tip(&l, "Free fall after burst, until the canopy opens");
            self.add(LayerId::FreeFall, &l);
        }
        if let Some(d) = plan.deployment {
            let m = dot(&ll(d.0, d.1), colour::FREE_FALL, "hw-deployment", 7.0);
            tip(
                &m,
                &format!("Canopy deployment at {}", units::altitude(d.2, u)),
            );
            self.add(LayerId::FreeFall, &m);
        }
        for r in plan
            .regions
            .iter()
            .filter(|r| r.kind == RegionKind::Landing)
        {
            let (class, opacity, dash, what) = if r.robust {
                (
                    "hw-region hw-landing hw-robust",
                    0.35,
                    None,
                    "Robust landing region: reachable under every wind and airspeed error",
                )
            } else {
                (
                    "hw-region hw-landing hw-nominal",
                    0.12,
                    Some("4 4"),
                    "Nominal landing region: reachable with the forecast winds",
                )
            };
            let ring: js_sys::Array = r.ring.iter().map(|p| ll(p.0, p.1)).collect();
            let p =
                Polygon::new_with_options(&ring, &poly_opts(colour::LANDING, class, opacity, dash));
            tip(
                &p,
                &format!("{what}, ground at {}", units::altitude(r.alt_m, u)),
            );
            self.add(LayerId::Landing, &p);
        }
        if plan.guided.len() > 1 {
            let l = Polyline::new_with_options(
                &path_latlngs(&plan.guided),
                &line_opts(colour::WAYPOINTS, "hw-guided", 3.0, None),
            );
            tip(
                &l,
                "Guided descent under the parafoil, through the waypoints",
            );
            self.add(LayerId::Waypoints, &l);
        }
        // Every waypoint but the last (the target itself) can be dragged.
        let last = plan.waypoints.len().saturating_sub(1);
        for (i, w) in plan.waypoints.iter().enumerate() {
            let at = ll(w.lat_deg, w.lon_deg);
            if i == last {
                let d = dot(&at, colour::WAYPOINTS, "hw-waypoint", 5.0);
                tip(
                    &d,
                    &format!(
                        "Last waypoint (the target), {}",
                        units::altitude(w.alt_m, u)
                    ),
                );
                self.add(LayerId::Waypoints, &d);
                continue;
            }
            let m = div_marker(
                &at,
                "hw-waypoint hw-waypoint-drag",
                true,
                &format!("waypoint {}", i + 1),
            );
            tip(
                &m,
                &format!(
                    "Waypoint {} at {} (drag to move)",
                    i + 1,
                    units::altitude(w.alt_m, u)
                ),
            );
            let (marker, cb) = (m.clone(), self.on_waypoint.clone());
            m.on_drag_end(Box::new(move |_| {
                let p = marker.get_lat_lng();
                cb(i, p.lat(), p.lng());
            }));
            self.add(LayerId::Waypoints, &m);
        }
        if plan.unguided.len() > 1 {
            let l = Polyline::new_with_options(
                &path_latlngs(&plan.unguided),
                &line_opts(colour::UNGUIDED, "hw-unguided", 2.0, Some("3 5")),
            );
            tip(&l, "Descent under a round parachute instead (comparison)");
            self.add(LayerId::Unguided, &l);
        }
        if let Some(g) = plan.unguided_landing {
            let d = dot(&ll(g.0, g.1), colour::UNGUIDED, "hw-unguided-landing", 7.0);
            tip(&d, "Where a round parachute would land");
            self.add(LayerId::Unguided, &d);
        }
        let end = plan
            .guided
            .last()
            .map(|p| (p.0, p.1))
            .unwrap_or(plan.target);
        self.landing.set_lat_lng(&ll(end.0, end.1));
        call(&self.landing, "unbindTooltip", &[]);
        tip(
            &self.landing,
            &format!("Predicted landing (plan){}", when(plan.landing_s)),
        );
        self.plan = Some(plan.clone());
        self.draw_corridors();
    }

    /// Shows the corridor at one altitude only (`None`: all of them).
    pub fn set_corridor_alt(&mut self, alt_m: Option<f64>) {
        self.corridor_alt_m = alt_m;
        self.draw_corridors();
    }

    fn draw_corridors(&self) {
        let g = self.group(LayerId::Corridors);
        g.clear_layers();
        let Some(plan) = &self.plan else { return };
        let (low, high) = plan
            .corridor_alts_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), a| {
                (l.min(*a), h.max(*a))
            });
        for r in plan
            .regions
            .iter()
            .filter(|r| r.kind == RegionKind::Corridor)
        {
            if self
                .corridor_alt_m
                .is_some_and(|a| (a - r.alt_m).abs() > 0.5)
            {
                continue;
            }
            let shade = altitude_colour(r.alt_m, low, high);
            let (class, opacity, dash) = if r.robust {
                ("hw-region hw-corridor hw-robust", 0.25, None)
            } else {
                ("hw-region hw-corridor hw-nominal", 0.0, Some("2 4"))
            };
            let ring: js_sys::Array = r.ring.iter().map(|p| ll(p.0, p.1)).collect();
            let p = Polygon::new_with_options(&ring, &poly_opts(&shade, class, opacity, dash));
            let kind = if r.robust { "robust" } else { "nominal" };
            tip(
                &p,
                &format!(
                    "Corridor ({kind}): where the payload must be at {} to reach the target",
                    units::altitude(r.alt_m, self.units)
                ),
            );
            g.add_layer(p.unchecked_ref());
        }
    }

    fn track(&mut self, source: &str) -> &mut LiveTrack {
        let map = self.map.clone();
        let group = self.groups[&LayerId::Live].clone();
        // Payloads take the palette's colours in the order they are first drawn.
        let own = ["tracker", "autopilot", "chase"];
        let payloads = self
            .live
            .keys()
            .filter(|s| !own.contains(&s.as_str()))
            .count();
        self.live.entry(source.to_string()).or_insert_with(|| {
            let shade = match source {
                "tracker" => colour::TRACKER,
                "autopilot" => colour::AUTOPILOT,
                "chase" => colour::CHASE,
                _ => colour::PAYLOADS[payloads % colour::PAYLOADS.len()],
            };
            let line = Polyline::new_with_options(
                &js_sys::Array::new(),
                &line_opts(shade, &format!("hw-track hw-track-{source}"), 3.0, None),
            );
            tip(&line, &format!("Track reported by {source}"));
            group.add_layer(line.unchecked_ref());
            let _ = map;
            LiveTrack {
                line,
                position: None,
                fixes: Vec::new(),
                drawn: 0,
            }
        })
    }

    /// Replaces a source's whole track (after loading it or refilling a gap); `recenter`
    /// for a different flight, so that a reconnect does not move the user's view.
    pub fn set_track(&mut self, source: &str, fixes: Vec<Fix>, recenter: bool) {
        let last = fixes.last().cloned();
        let t = self.track(source);
        t.fixes = fixes;
        Self::redraw(t);
        if let Some(last) = last {
            self.move_position(source, &last);
            if recenter {
                self.center_on(&last);
            }
        }
    }

    /// Cuts every live track back to the fixes before `before_ms` (a replay restarting or
    /// seeking: the replayed fixes then grow it again).
    pub fn truncate_tracks(&mut self, before_ms: i64) {
        let mut lasts = Vec::new();
        for (source, t) in self.live.iter_mut() {
            t.fixes.retain(|f| f.time_ms < before_ms);
            Self::redraw(t);
            if let Some(f) = t.fixes.last() {
                lasts.push((source.clone(), f.clone()));
            }
        }
        for (source, f) in lasts {
            self.move_position(&source, &f);
        }
    }

    /// Makes `source` the payload; the old and new payloads' markers are redrawn as the
    /// other kind when their tracks are next set.
    pub fn set_primary(&mut self, source: &str) {
        if self.primary == source {
            return;
        }
        for s in [&self.primary, source] {
            if let Some(m) = self.live.get_mut(s).and_then(|t| t.position.take()) {
                m.remove();
            }
        }
        self.primary = source.to_string();
    }

    /// Drops every live track (a different flight is shown).
    pub fn clear_tracks(&mut self) {
        for (_, t) in self.live.drain() {
            t.line.remove();
            if let Some(m) = t.position {
                m.remove();
            }
        }
    }

    fn redraw(t: &mut LiveTrack) {
        let shown = track_for_display(&t.fixes, MAX_TRACK_POINTS);
        let latlngs: js_sys::Array = shown.iter().map(|f| ll(f.lat_deg, f.lon_deg)).collect();
        t.line.set_lat_lngs(&latlngs);
        t.drawn = shown.len();
    }

    /// Appends one live fix; when the drawn line outgrows the budget it is decimated again.
    pub fn push(&mut self, source: &str, fix: Fix) {
        let t = self.track(source);
        let first = t.fixes.is_empty();
        t.fixes.push(fix.clone());
        if t.drawn >= MAX_TRACK_POINTS + MAX_TRACK_POINTS / 4 {
            Self::redraw(t);
        } else {
            t.line.add_lat_lng(&ll(fix.lat_deg, fix.lon_deg));
            t.drawn += 1;
        }
        self.move_position(source, &fix);
        if first {
            self.center_on(&fix);
        } else if self.follow && source == self.primary {
            self.map.pan_to(&ll(fix.lat_deg, fix.lon_deg));
        }
    }

    /// A source's fixes drawn, oldest first.
    pub fn fixes(&self, source: &str) -> &[Fix] {
        self.live.get(source).map_or(&[], |t| &t.fixes)
    }

    /// Centres on a newly shown flight at the zoom used to follow one.
    fn center_on(&self, fix: &Fix) {
        self.map
            .set_view(&ll(fix.lat_deg, fix.lon_deg), FOLLOW_ZOOM);
    }

    /// Moves a source's position marker; the tracker's is the payload, with its
    /// coordinates written beside it.
    fn move_position(&mut self, source: &str, fix: &Fix) {
        let at = ll(fix.lat_deg, fix.lon_deg);
        let group = self.groups[&LayerId::Live].clone();
        let u = self.units;
        let payload = source == self.primary;
        let t = self.track(source);
        let m = match &t.position {
            Some(m) => {
                m.set_lat_lng(&at);
                m.clone()
            }
            None => {
                let (class, html) = if payload {
                    (
                        format!("hw-position hw-position-{source} hw-payload"),
                        r#"<span class="hw-payload-pos"></span>"#,
                    )
                } else {
                    (format!("hw-position hw-position-{source}"), "")
                };
                let m = html_marker(&at, &class, false, source, html);
                tip(&m, source);
                group.add_layer(m.unchecked_ref());
                t.position = Some(m.clone());
                m
            }
        };
        let alt = fix
            .alt_m
            .map(|a| format!(", {}", units::altitude(a, u)))
            .unwrap_or_default();
        let what = match source {
            "tracker" => "Payload (tracker)",
            "autopilot" => "Autopilot",
            s => s,
        };
        call(
            &m,
            "setTooltipContent",
            &[&format!("{what} at {}{alt}", units::clock_utc(fix.time_ms)).into()],
        );
        if payload {
            let el =
                call(&m, "getElement", &[]).and_then(|e| e.dyn_into::<web_sys::Element>().ok());
            if let Some(span) = el.and_then(|e| e.query_selector(".hw-payload-pos").ok().flatten())
            {
                span.set_text_content(Some(&units::position(fix.lat_deg, fix.lon_deg)));
            }
        }
    }

    /// Draws the live predicted landing (where the landing marker moves too), the
    /// landing if released now, the predicted burst and the reachable region.
    pub fn set_live_prediction(&self, p: &LivePrediction, landing_text: &str) {
        let g = self.group(LayerId::LivePrediction);
        g.clear_layers();
        let put = |pt: &Option<GeoPoint>, class: &str, shade: &str, text: &str| {
            if let Some(q) = pt {
                let d = dot(&ll(q.lat_deg, q.lon_deg), shade, class, 7.0);
                tip(&d, text);
                g.add_layer(d.unchecked_ref());
            }
        };
        put(
            &p.landing,
            "hw-live-landing",
            colour::LIVE_LANDING,
            landing_text,
        );
        put(
            &p.landing_if_released_now,
            "hw-live-release",
            colour::LIVE_RELEASE,
            "Landing if released (cut down) now",
        );
        put(
            &p.burst,
            "hw-live-burst",
            colour::BURST,
            "Burst predicted from the live ascent",
        );
        if let Some(q) = &p.landing {
            self.landing.set_lat_lng(&ll(q.lat_deg, q.lon_deg));
            call(&self.landing, "setTooltipContent", &[&landing_text.into()]);
        }
        for ring in p.reachable_region.iter().flat_map(polygon_rings) {
            let latlngs: js_sys::Array = ring.iter().map(|q| ll(q.0, q.1)).collect();
            let opts = poly_opts(
                colour::LIVE_LANDING,
                "hw-region hw-live-region",
                0.15,
                Some("5 3"),
            );
            let poly = Polygon::new_with_options(&latlngs, &opts);
            tip(&poly, "Region the parafoil can still reach from here");
            g.add_layer(poly.unchecked_ref());
        }
    }

    /// Draws Monte Carlo landing points.
    pub fn set_scatter(&self, points: &[(f64, f64)]) {
        let g = self.group(LayerId::MonteCarlo);
        g.clear_layers();
        for &(lat, lon) in points {
            let d = dot(&ll(lat, lon), colour::SCATTER, "hw-scatter", 3.0);
            tip(&d, "Monte Carlo landing (one simulated descent)");
            g.add_layer(d.unchecked_ref());
        }
    }
}

/// How much of the map the panels cover, (top, left, bottom, right) px: the flight panel
/// over the top left (a strip across the top on a phone), the side panel a bottom sheet on
/// a phone (on a desktop it sits beside the map).
fn covered_by_panels() -> (f64, f64, f64, f64) {
    let doc = web_sys::window().and_then(|w| w.document());
    let rect = |id: &str| {
        doc.as_ref()
            .and_then(|d| d.get_element_by_id(id))
            .map(|e| e.get_bounding_client_rect())
    };
    let (Some(map), status, side) = (rect("map"), rect("status"), rect("side")) else {
        return (0.0, 0.0, 0.0, 0.0);
    };
    let mut pad = (0.0, 0.0, 0.0, 0.0);
    for r in [status, side].into_iter().flatten() {
        let overlap_w = r.right().min(map.right()) - r.left().max(map.left());
        let overlap_h = r.bottom().min(map.bottom()) - r.top().max(map.top());
        if overlap_w <= 0.0 || overlap_h <= 0.0 {
            continue;
        }
        if overlap_w > 0.6 * map.width() {
            // A strip across the map: at its top or bottom.
            if r.top() - map.top() < map.bottom() - r.bottom() {
                pad.0 = f64::max(pad.0, r.bottom() - map.top());
            } else {
                pad.2 = f64::max(pad.2, map.bottom() - r.top());
            }
        } else if r.left() - map.left() < map.right() - r.right() {
            pad.1 = f64::max(pad.1, r.right() - map.left());
        } else {
            pad.3 = f64::max(pad.3, map.right() - r.left());
        }
    }
    pad
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_top_corridor_is_red_and_the_bottom_green() {
        assert_eq!(altitude_colour(5000.0, 1800.0, 5000.0), "hsl(0, 80%, 45%)");
        assert_eq!(
            altitude_colour(1800.0, 1800.0, 5000.0),
            "hsl(120, 80%, 45%)"
        );
        assert_eq!(altitude_colour(3400.0, 1800.0, 5000.0), "hsl(60, 80%, 45%)");
    }
}
