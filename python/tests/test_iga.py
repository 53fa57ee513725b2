"""The IGA bindings: the Rust functions of src/iga/, checked against their definitions and the
CLI's `evolve` run."""

import csv

import numpy as np
import pytest

import facevo


@pytest.fixture(scope="module")
def population():
    return [facevo.Chromosome.random(s) for s in range(8)]


def test_similarity_is_symmetric_and_sim_i_is_the_mean_pairwise_similarity(population):
    a, b = population[:2]
    assert facevo.similarity(a, b) == facevo.similarity(b, a)
    assert 0.0 <= facevo.similarity(a, b) <= 1.0
    assert facevo.similarity(a, a) > facevo.similarity(a, b)
    pairs = [facevo.similarity(x, y) for i, x in enumerate(population)
             for y in population[i + 1:]]
    assert facevo.sim_i(population) == pytest.approx(np.mean(pairs), rel=1e-12)
    w = [1.0] * 134
    assert facevo.similarity(a, b, weights=w) != facevo.similarity(a, b)
    with pytest.raises(facevo.FacevoError, match="weight"):
        facevo.similarity(a, b, weights=[-1.0] * 134)
    with pytest.raises(facevo.FacevoError, match="at least 2"):
        facevo.sim_i(population[:1])


def test_users_rate_by_thresholds_and_votes(population):
    users = facevo.SimulatedUsers(
        [facevo.Individual(f"u{j}", facevo.Chromosome.random(100 + j)) for j in range(6)])
    assert len(users) == 6 and users.ids[0] == "u0"
    r = users.rate(population)
    assert r["sim_i"] == facevo.sim_i(population)
    thc, thv = facevo.thresholds(r["sim_i"])
    assert r["thresholds"] == (thc, thv) and thv > thc
    for i, c in enumerate(population):
        s = users.similarities(c)
        assert r["collects"][i] == int((s > thc).sum())
        assert r["saves"][i] == int((s > thv).sum())
        assert r["fitness"][i] == r["collects"][i] + 2 * r["saves"][i]
    with pytest.raises(facevo.FacevoError, match="no users"):
        facevo.SimulatedUsers([])


def test_evolve_one_generation_is_seeded_and_carries_the_two_fittest(population):
    fitness = [float(i % 4) for i in range(len(population))]
    kids, carried = facevo.evolve(population, fitness, seed=4, operator="uniform")
    again, _ = facevo.evolve(population, fitness, seed=4, operator="uniform")
    assert kids == again and len(kids) == len(population)
    assert carried[:-2] == [None] * (len(population) - 2)
    assert sorted(carried[-2:]) == [3, 7]  # the fittest, ties to the lower index
    assert kids[-2:] == [population[3], population[7]]
    assert facevo.evolve(population, fitness, seed=5, operator="uniform")[0] != kids
    h = facevo.DiversityTracker()
    facevo.evolve(population, fitness, seed=4, history=h)  # exclusion zones read div(t)
    with pytest.raises(facevo.FacevoError, match="fitness: 3 values"):
        facevo.evolve(population, [1.0] * 3, seed=1)
    with pytest.raises(facevo.FacevoError, match="operator"):
        facevo.evolve(population, fitness, seed=1, operator="nope")
    with pytest.raises(facevo.FacevoError, match="pm"):
        facevo.evolve(population, fitness, seed=1, mutation_rate=2.0)
    # simI and fitness are checked wherever they are taken.
    for bad in (float("nan"), -5.0, 7.0):
        with pytest.raises(facevo.FacevoError, match="sim_i"):
            facevo.thresholds(bad)
    with pytest.raises(facevo.FacevoError, match=r"fitness\[0\] = NaN"):
        h.observe([float("nan")], 0.5)
    with pytest.raises(facevo.FacevoError, match="empty"):
        h.observe([], 0.5)


def test_evolve_simulated_matches_the_cli_metrics(tmp_path, cli):
    cli("users", "--count", "20", "--seed", "1", "-o", tmp_path / "users.tsv")
    cli("evolve", "--users", tmp_path / "users.tsv", "--operator", "exclusion", "-N", "10",
        "-G", "5", "--seed", "7", "-q", "-o", tmp_path / "run")
    users = facevo.SimulatedUsers.read(tmp_path / "users.tsv")
    metrics = facevo.evolve_simulated(users, seed=7, population_size=10, generations=5,
                                      populations=True)
    with open(tmp_path / "run" / "metrics.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(metrics) == 5
    for row, m in zip(rows, metrics):
        assert int(row["generation"]) == m["generation"]
        assert float(row["mean_f"]) == pytest.approx(m["mean_f"], abs=1e-9)
        assert float(row["sim_i"]) == pytest.approx(m["sim_i"], abs=1e-6)
        assert len(m["population"]) == 10
