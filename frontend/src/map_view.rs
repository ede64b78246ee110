//! The Leaflet map: grid background, the live track as a polyline, the current position
//! as a marker.

use homeward_wire::Fix;
use leaflet::{LatLng, Map, MapOptions, Marker, Polyline, PolylineOptions};
use web_sys::HtmlElement;

use crate::grid;

/// Where the map looks before the first fix arrives (the EOSS launch site, Colorado).
const START_VIEW: (f64, f64, f64) = (39.62, -104.04, 12.0);

pub struct MapView {
    map: Map,
    track: Polyline,
    marker: Option<Marker>,
    points: usize,
}

impl MapView {
    pub fn new(el: &HtmlElement) -> Result<Self, wasm_bindgen::JsValue> {
        let map = Map::new_with_element(el, &MapOptions::default())?;
        map.set_view(&LatLng::new(START_VIEW.0, START_VIEW.1), START_VIEW.2);
        grid::layer().add_to(&map);
        let opts = PolylineOptions::default();
        opts.set_color("#d62728".into());
        opts.set_weight(3.0);
        let track = Polyline::new_with_options(&js_sys::Array::new(), &opts);
        track.add_to(&map);
        Ok(Self {
            map,
            track,
            marker: None,
            points: 0,
        })
    }

    /// Replaces the whole track (after loading it from the API or reconnecting); `recenter`
    /// when it is a different flight, so that a reconnect does not move the user's view.
    pub fn set_track(&mut self, fixes: &[Fix], recenter: bool) {
        let latlngs: js_sys::Array = fixes
            .iter()
            .map(|f| LatLng::new(f.lat_deg, f.lon_deg))
            .collect();
        self.track.set_lat_lngs(&latlngs);
        self.points = fixes.len();
        if let Some(last) = fixes.last() {
            self.move_marker(last);
            if recenter {
                self.center_on(last);
            }
        }
    }

    /// Appends one live fix and moves the marker to it.
    pub fn push(&mut self, fix: &Fix) {
        let first = self.points == 0;
        self.track
            .add_lat_lng(&LatLng::new(fix.lat_deg, fix.lon_deg));
        self.points += 1;
        self.move_marker(fix);
        if first {
            self.center_on(fix);
        }
    }

    fn center_on(&self, fix: &Fix) {
        self.map
            .set_view(&LatLng::new(fix.lat_deg, fix.lon_deg), self.map.get_zoom());
    }

    fn move_marker(&mut self, fix: &Fix) {
        let at = LatLng::new(fix.lat_deg, fix.lon_deg);
        match &self.marker {
            Some(m) => m.set_lat_lng(&at),
            None => {
                let m = Marker::new(&at);
                m.add_to(&self.map);
                self.marker = Some(m);
            }
        }
    }
}
