//! The plain grid background used when no tile source is configured: each tile is drawn
//! locally as a bordered square labelled with its north-west corner, so the map never
//! shows broken tile images and still gives a sense of position and scale.

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// North-west corner (lat, lon) in degrees of Web Mercator tile (x, y) at zoom z.
pub fn tile_corner_deg(x: f64, y: f64, z: f64) -> (f64, f64) {
    let n = 2f64.powf(z);
    let lon = x / n * 360.0 - 180.0;
    let lat = (std::f64::consts::PI * (1.0 - 2.0 * y / n))
        .sinh()
        .atan()
        .to_degrees();
    (lat, lon)
}

/// Label for a tile corner, with as many decimals as the zoom makes meaningful.
pub fn corner_label(lat: f64, lon: f64, z: f64) -> String {
    let decimals = ((z - 2.0) / 3.0).ceil().clamp(0.0, 5.0) as usize;
    let ns = if lat >= 0.0 { 'N' } else { 'S' };
    let ew = if lon >= 0.0 { 'E' } else { 'W' };
    format!(
        "{:.*}°{ns} {:.*}°{ew}",
        decimals,
        lat.abs(),
        decimals,
        lon.abs()
    )
}

/// A Leaflet GridLayer whose tiles are drawn in the page, not fetched.
pub fn layer() -> leaflet::GridLayer {
    let layer = leaflet::GridLayer::new();
    let create_tile = Closure::<dyn Fn(JsValue) -> JsValue>::new(|coords: JsValue| {
        let get = |k: &str| {
            js_sys::Reflect::get(&coords, &k.into())
                .ok()
                .and_then(|v| v.as_f64())
                .unwrap_or(0.0)
        };
        let (x, y, z) = (get("x"), get("y"), get("z"));
        let (lat, lon) = tile_corner_deg(x, y, z);
        let doc = gloo_utils_document();
        let Ok(tile) = doc.create_element("div") else {
            return JsValue::NULL;
        };
        tile.set_class_name("grid-tile");
        tile.set_text_content(Some(&corner_label(lat, lon, z)));
        tile.unchecked_into::<JsValue>()
    });
    let _ = js_sys::Reflect::set(&layer, &"createTile".into(), create_tile.as_ref());
    // The layer lives as long as the page.
    create_tile.forget();
    layer
}

fn gloo_utils_document() -> web_sys::Document {
    web_sys::window()
        .and_then(|w| w.document())
        .expect("console runs in a browser page")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoom_zero_tile_spans_the_mercator_world() {
        let (lat, lon) = tile_corner_deg(0.0, 0.0, 0.0);
        assert!((lat - 85.051_128_78).abs() < 1e-6);
        assert_eq!(lon, -180.0);
        let (lat, lon) = tile_corner_deg(1.0, 1.0, 1.0);
        assert!(lat.abs() < 1e-9 && lon.abs() < 1e-9);
    }

    #[test]
    fn labels_name_the_hemisphere_and_grow_decimals_with_zoom() {
        assert_eq!(corner_label(39.62, -104.04, 2.0), "40°N 104°W");
        assert_eq!(corner_label(-33.5, 151.25, 11.0), "33.500°S 151.250°E");
    }
}
