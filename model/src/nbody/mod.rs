//! N-body engine: heliocentric equations of motion with the indirect term [E17 (4.2)],
//! disc forces (4.7–4.10), four integrators (IAS15, WHFast, a TRACE-class hybrid and
//! Bulirsch–Stoer), events located inside steps, orbital elements, and the resumable run that
//! settles events (collision model, or a contact hook such as the SPH hand-off).
//!
//! Units everywhere: AU, M_sun and the Gaussian year (365.2568983 d) with G = 4π² exactly;
//! velocities in AU/yr.

pub mod averaged;
pub mod body;
pub mod bs;
pub mod contact;
pub mod elements;
pub mod event_log;
pub mod events;
pub mod forces;
pub mod hybrid;
pub mod ias15;
pub mod inner_edge;
pub mod integrator;
pub mod kepler;
mod landing;
mod radau;
pub mod run;
pub mod simulation;
pub mod splitting;
pub mod whfast;

pub use body::{Body, Damping, Star};
pub use event_log::{EventRecord, SphNote};
pub use events::{Event, EventKind};
pub use integrator::{Integrate, Integrator, IntegratorName};
pub use run::{ContactHook, Envelope, ModelOnly, NbodyRun, Pending};
pub use simulation::{Simulation, Stop};
