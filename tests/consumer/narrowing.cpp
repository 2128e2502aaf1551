// Implicit double-to-int conversion: fine for this project, an error under
// -Wconversion -Werror, which tiled_ecm must keep to its own targets.
int consumer_truncate(double d) { return d; }
