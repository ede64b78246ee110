//! Homeward ground station. Data flows one way:
//! links → decode → store → live / API → console.

pub mod api;
pub mod auth;
pub mod cli;
pub mod config;
pub mod console;
pub mod decode;
pub mod demo;
pub mod doctor;
pub mod export;
pub mod forecast;
pub mod forecast_fetch;
pub mod import;
pub mod jobs;
pub mod links;
pub mod live;
pub mod live_planning;
pub mod mission;
pub mod replay;
pub mod serve;
pub mod signing;
pub mod store;
pub mod vehicle;
pub mod wind;
pub mod window;
