#!/usr/bin/env python3
"""Writes the tiny OpenFOAM case that make_fixtures.sh meshes, runs and converts: a 1 x 0.75 x 0.5
box of 4 x 3 x 2 cells (cell edge 0.25), one wall patch, and an initial field 0/U given per cell as
the analytic U = (y, -x, 0.5 z) at the cell centre (a nonuniform list, so the converted files hold
known values). icoFoam then runs two steps of 0.01 so the converters see a time series."""

import os
import sys

NX, NY, NZ, H = 4, 3, 2, 0.25

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{loc}";
    object      {obj};
}}
"""


def write(case, loc, obj, cls, body):
    os.makedirs(os.path.join(case, loc), exist_ok=True)
    with open(os.path.join(case, loc, obj), "w") as f:
        f.write(HEADER.format(cls=cls, loc=loc, obj=obj) + body)


def main(case):
    lx, ly, lz = NX * H, NY * H, NZ * H
    write(case, "system", "blockMeshDict", "dictionary", f"""
scale 1;
vertices ((0 0 0) ({lx} 0 0) ({lx} {ly} 0) (0 {ly} 0) (0 0 {lz}) ({lx} 0 {lz}) ({lx} {ly} {lz}) (0 {ly} {lz}));
blocks (hex (0 1 2 3 4 5 6 7) ({NX} {NY} {NZ}) simpleGrading (1 1 1));
edges ();
boundary
(
    walls
    {{
        type wall;
        faces ((0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7));
    }}
);
mergePatchPairs ();
""")
    write(case, "system", "controlDict", "dictionary", """
application icoFoam;
startFrom startTime;
startTime 0;
stopAt endTime;
endTime 0.02;
deltaT 0.01;
writeControl timeStep;
writeInterval 1;
purgeWrite 0;
writeFormat ascii;
writePrecision 8;
writeCompression off;
timeFormat general;
timePrecision 6;
runTimeModifiable false;
""")
    write(case, "system", "fvSchemes", "dictionary", """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; }
laplacianSchemes { default Gauss linear orthogonal; }
interpolationSchemes { default linear; }
snGradSchemes { default orthogonal; }
""")
    write(case, "system", "fvSolution", "dictionary", """
solvers
{
    p { solver PCG; preconditioner DIC; tolerance 1e-06; relTol 0.05; }
    pFinal { $p; relTol 0; }
    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }
}
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
""")
    write(case, "constant", "transportProperties", "dictionary", "\nnu 0.01;\n")
    cells = []
    for k in range(NZ):
        for j in range(NY):
            for i in range(NX):
                x, y, z = (i + 0.5) * H, (j + 0.5) * H, (k + 0.5) * H
                cells.append(f"({y!r} {-x!r} {0.5 * z!r})")
    write(case, "0", "U", "volVectorField", f"""
dimensions [0 1 -1 0 0 0 0];
internalField nonuniform List<vector>
{len(cells)}
(
{chr(10).join(cells)}
);
boundaryField
{{
    walls {{ type zeroGradient; }}
}}
""")
    write(case, "0", "p", "volScalarField", """
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    walls { type zeroGradient; }
}
""")


if __name__ == "__main__":
    main(sys.argv[1])
