//! # rotometer-server
//!
//! The study server behind `rotometer serve`: studies → cohorts → participants, devices and
//! their calibration profiles, recordings (content-addressed, write-once), durable analysis jobs
//! and laterality summaries over a REST API. The science comes from `rotometer-core` only.
//!
//! Layout: [`app`] (state, router, start-up, shutdown), [`config`], [`error`] (one error enum →
//! problem+json), [`auth`] (tokens, roles), [`db`] (all SQL), [`storage`] (file store behind a
//! trait), [`upload`] (streamed bodies), [`jobs`] (the queue's workers), [`analysis`] and [`validation`]
//! (the bridges to `rotometer-core`), [`handlers`] (one file per resource), [`openapi`].

pub mod analysis;
pub mod app;
pub mod auth;
pub mod config;
pub mod db;
pub mod error;
pub mod extract;
pub mod handlers;
pub mod jobs;
pub mod names;
pub mod object_refs;
pub mod openapi;
pub mod storage;
pub mod timeutil;
pub mod upload;
pub mod validation;
