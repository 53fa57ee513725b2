"""Chromosomes and population files: the CLI's formats, read and written by the library."""

import pickle

import numpy as np
import pytest

import facevo


def test_chromosome_validates_and_round_trips_through_text():
    c = facevo.Chromosome.random(7)
    assert len(c) == facevo.GENE_COUNT == 134
    assert c.genes.dtype == np.float64 and c.genes.shape == (134,)
    assert facevo.Chromosome.parse(str(c)) == c
    assert facevo.Chromosome(c.genes) == c
    assert facevo.Chromosome(list(c.genes)) == c
    assert c[0] == c.gene(1) and c[-1] == c.gene(134)
    assert pickle.loads(pickle.dumps(c)) == c
    assert facevo.Chromosome.random(7) == c != facevo.Chromosome.random(8)
    # Hashable like the value it is: equal chromosomes are one set member and one dict key.
    assert len({c, facevo.Chromosome.random(7), facevo.Chromosome.random(8)}) == 2
    assert {c: "seven"}[facevo.Chromosome.parse(str(c))] == "seven"
    minus_zero = facevo.Chromosome([-0.0] * 134)
    assert minus_zero == facevo.Chromosome.neutral()
    assert hash(minus_zero) == hash(facevo.Chromosome.neutral())


def test_bad_genes_raise_facevo_error_with_the_library_message():
    with pytest.raises(facevo.FacevoError, match=r"133 values, expected 134"):
        facevo.Chromosome([0.0] * 133)
    with pytest.raises(ValueError, match=r"gene 1 \(expr1\.brow_l\.x1\) = 5: expected \[-1, 1\]"):
        facevo.Chromosome([5.0] + [0.0] * 133)
    with pytest.raises(facevo.FacevoError, match=r"gene number 0: expected 1..=134"):
        facevo.Chromosome.neutral().gene(0)
    assert issubclass(facevo.FacevoError, ValueError)


def test_population_text_and_jsonl_round_trip(tmp_path):
    inds = [facevo.Individual(f"ind-{i}", facevo.Chromosome.random(i),
                              extra={"note": i} if i else None) for i in range(4)]
    for fmt in ("text", "jsonl"):
        path = tmp_path / f"pop.{'tsv' if fmt == 'text' else 'jsonl'}"
        facevo.write_population(path, inds, format=fmt, header="made in a test")
        back = facevo.read_population(path)
        assert [b.id for b in back] == [i.id for i in inds]
        assert [b.chromosome for b in back] == [i.chromosome for i in inds]
        assert [b.line for b in back] == ([3, 4, 5, 6] if fmt == "text" else [1, 2, 3, 4])  # text: two # lines first
        assert path.read_text() == facevo.format_population(inds, format=fmt,
                                                            header="made in a test")
    assert back[1].extra == {"note": 1}


def test_the_cli_reads_what_python_writes_and_back(tmp_path, cli):
    cli("random", "--count", "3", "--seed", "11", "-o", tmp_path / "cli.tsv")
    inds = facevo.read_population(tmp_path / "cli.tsv")
    assert len(inds) == 3
    facevo.write_population(tmp_path / "py.jsonl", inds, format="jsonl")
    out = cli("inspect", tmp_path / "py.jsonl", "--json").stdout
    assert all(i.id in out for i in inds)


def test_bad_files_name_the_file_line_and_value(tmp_path):
    bad = tmp_path / "bad.tsv"
    good = "\t".join(["a"] + ["0"] * 134)
    bad.write_text(good + "\n" + "\t".join(["b", "7"] + ["0"] * 133) + "\n")
    with pytest.raises(facevo.FacevoError) as e:
        facevo.read_population(bad)
    msg = str(e.value)
    assert "bad.tsv" in msg and "line 2" in msg and "= 7" in msg
    with pytest.raises(facevo.FacevoError, match="missing.tsv"):
        facevo.read_population(tmp_path / "missing.tsv")
    with pytest.raises(facevo.FacevoError, match=r"<mine>"):
        facevo.parse_population("x\t1\n", source="<mine>")
    one = [facevo.Individual("a", facevo.Chromosome.neutral())]
    with pytest.raises(facevo.FacevoError, match="is a directory"):
        facevo.write_population(tmp_path, one)


def test_only_files_that_read_back_are_written(tmp_path):
    """No file that read_population (or the CLI) would refuse: none, or an id twice."""
    c = facevo.Chromosome.neutral()
    with pytest.raises(facevo.FacevoError, match="none"):
        facevo.write_population(tmp_path / "empty.tsv", [])
    with pytest.raises(facevo.FacevoError, match=r'individuals\[1\]: id "a"'):
        facevo.write_population(tmp_path / "dup.tsv", [facevo.Individual("a", c)] * 2)
    assert not list(tmp_path.iterdir())
    # JSON Lines records' own fields and NaN are refused where the extra is given.
    with pytest.raises(facevo.FacevoError, match='key "id"'):
        facevo.Individual("b", c, {"id": "zzz", "note": 1})
    with pytest.raises(facevo.FacevoError, match="extra"):
        facevo.Individual("b", c, {"note": float("nan")})
    with pytest.raises(facevo.FacevoError, match="format"):
        facevo.format_population([facevo.Individual("a", c)], format="csv")
