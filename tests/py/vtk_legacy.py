"""A reader of the legacy ASCII VTK files written by yade_geogrid.procedures.paraview, for the tests:
written independently of the writer, from the file format's description."""
import numpy as np


def read(path):
    """{'POINTS': (N, 3), 'VERTICES'/'LINES'/'CELLS': list of index lists, 'CELL_TYPES': array,
    'point': {name: array}, 'cell': {name: array}} of one legacy ASCII file."""
    tokens = open(path).read().split("\n")
    assert tokens[0].startswith("# vtk DataFile Version"), tokens[0]
    assert tokens[2].strip() == "ASCII"
    words = " ".join(tokens[4:]).split()
    out, k, data = {"point": {}, "cell": {}}, 0, None
    while k < len(words):
        w = words[k]
        if w == "POINTS":
            n = int(words[k + 1])
            out["POINTS"] = np.array(words[k + 3:k + 3 + 3 * n], dtype=float).reshape(n, 3)
            k += 3 + 3 * n
        elif w in ("VERTICES", "LINES", "CELLS"):
            n, size = int(words[k + 1]), int(words[k + 2])
            flat = [int(x) for x in words[k + 3:k + 3 + size]]
            cells, j = [], 0
            while j < size:
                cells.append(flat[j + 1:j + 1 + flat[j]])
                j += 1 + flat[j]
            assert len(cells) == n
            out[w] = cells
            k += 3 + size
        elif w == "CELL_TYPES":
            n = int(words[k + 1])
            out[w] = np.array(words[k + 2:k + 2 + n], dtype=int)
            k += 2 + n
        elif w in ("POINT_DATA", "CELL_DATA"):
            data = ("point" if w == "POINT_DATA" else "cell", int(words[k + 1]))
            k += 2
        elif w == "SCALARS":
            name = words[k + 1]
            assert words[k + 4] == "LOOKUP_TABLE"
            n = data[1]
            out[data[0]][name] = np.array(words[k + 6:k + 6 + n], dtype=float)
            k += 6 + n
        elif w == "VECTORS":
            name, n = words[k + 1], data[1]
            out[data[0]][name] = np.array(words[k + 3:k + 3 + 3 * n], dtype=float).reshape(n, 3)
            k += 3 + 3 * n
        else:
            raise ValueError(f"{path}: unexpected word {w!r}")
    return out
