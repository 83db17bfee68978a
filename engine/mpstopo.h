// placeholder
#pragma once
#include "engine/optimize/optimizer.h"
