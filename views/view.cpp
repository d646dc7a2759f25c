#include "views/view.hpp"
