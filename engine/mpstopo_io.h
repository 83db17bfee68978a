// placeholder
#pragma once
#include "engine/io/scene.h"
