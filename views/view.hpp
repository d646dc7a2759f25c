#pragma once
// Common interface of the views; each view draws from an immutable results snapshot.
namespace ta::views {}
