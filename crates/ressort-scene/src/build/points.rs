//! `[[particles]]` and `[[spring_network]]`: free point masses, and point masses joined by springs
//! (lecture §2), as points, springs and pins of the shared mechanical system.

use ressort_core::{Family, SpringTopology, WorldObject};

use super::assembly::{initial_lengths, Assembly};
use crate::desc::{ParticlesDesc, SpringNetworkDesc};

/// Each particle set: its points, at their initial velocities.
pub(super) fn add_particles(assembly: &mut Assembly, sets: &[ParticlesDesc]) {
    for p in sets {
        let n = p.positions.len();
        let first = assembly.add_points(&p.positions, p.velocities.as_ref(), p.mass.values(n));
        assembly.objects.push(WorldObject::new(&p.name, Family::Particles, first..first + n));
    }
}

/// Each spring network: its points, its springs (rest lengths as given, or the initial distances), pins.
pub(super) fn add_spring_networks(assembly: &mut Assembly, networks: &[SpringNetworkDesc]) {
    for net in networks {
        let n = net.positions.len();
        let m = net.springs.len();
        let first = assembly.add_points(&net.positions, net.velocities.as_ref(), net.mass.values(n));
        let springs: Vec<[usize; 2]> = net.springs.iter().map(|&[i, j]| [i as usize, j as usize]).collect();
        let rest = match &net.rest_lengths {
            Some(r) => r.values(m),
            None => initial_lengths(&net.positions, &springs),
        };
        let pins: Vec<usize> = net.pins.iter().map(|&p| p as usize).collect();
        let damping = net.damping.as_ref().map_or_else(|| vec![0.0; m], |d| d.values(m));
        assembly.add_springs(first, &springs, &rest, net.stiffness.values(m), damping, &pins);
        let topology = SpringTopology { ends: springs, rest_lengths: rest };
        assembly.objects.push(WorldObject::new(&net.name, Family::SpringNetwork(topology), first..first + n));
    }
}
