/* The one place the generated route tables are defined. */
#define ROUTES_IMPLEMENTATION
#include "routes.h"
