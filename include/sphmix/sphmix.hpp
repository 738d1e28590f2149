#pragma once
/// \file
/// Umbrella header: everything sphmix ships.

#include <sphmix/core/positive_part.hpp>
#include <sphmix/core/types.hpp>
#include <sphmix/kernel/concepts.hpp>
#include <sphmix/kernel/cubic_spline.hpp>
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/neighbour/brute_force.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/neighbour/concepts.hpp>
#include <sphmix/operators/sph.hpp>
#include <sphmix/parallel/for_each.hpp>
#include <sphmix/particles/concepts.hpp>
#include <sphmix/particles/fields.hpp>
#include <sphmix/particles/particle_set.hpp>
