//! Homeward mission console (wasm32). Leaflet is loaded by index.html as the global `L`.

mod api;
mod app;
mod grid;
mod live;
mod map_view;

fn main() {
    yew::Renderer::<app::App>::new().render();
}
