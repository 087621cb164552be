/* io/xdmf.c: the XDMF (version 3) companion of an H5MD particle file, so that
 * ParaView (and VisIt) open a checkpoint or a snapshot series as points
 * with Radius, Velocity and Id.  The .xmf holds no data, only the layout:
 * every DataItem points into the .h5 next to it (docs/formats.md).
 * Not a general XDMF writer: the layout of our own files only. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "io/h5.h"
#include "grainpress/alloc.h"

/* Frame k of a (nframes, n, c) time series, as an XDMF hyperslab of n x c. */
static void put_slab(FILE *f, const gp_xdmf_desc *d, size_t k, const char *ds, int c) {
  fprintf(f,
          "        <DataItem ItemType=\"HyperSlab\" Dimensions=\"%zu %d\" Type=\"HyperSlab\">\n"
          "          <DataItem Dimensions=\"3 3\" Format=\"XML\">%zu 0 0 1 1 1 1 %zu %d</DataItem>\n"
          "          <DataItem Dimensions=\"%zu %zu %d\" NumberType=\"Float\" Precision=\"8\" "
          "Format=\"HDF\">%s:%s</DataItem>\n"
          "        </DataItem>\n",
          d->n, c, k, d->n, c, d->nframes, d->n, c, d->h5name, ds);
}

gp_rc gp_xdmf_write(const char *xmf_path, const gp_xdmf_desc *d, gp_error *err) {
  gp_rc rc = GP_OK;
  char *tmp = gp_path_cat(xmf_path, ".tmp");
  FILE *f = fopen(tmp, "w");
  if (!f) {
    rc = gp_error_set(err, GP_ERR_IO, "cannot create %s: %s", tmp, strerror(errno));
    goto end;
  }
  fprintf(f,
          "<?xml version=\"1.0\" ?>\n"
          "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
          "<!-- grainpress: grains of %s as points; open this file in ParaView -->\n"
          "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
          "  <Domain>\n"
          "    <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
          d->h5name);
  for (size_t k = 0; k < d->nframes; k++) {
    fprintf(f,
            "      <Grid Name=\"frame_%zu\" GridType=\"Uniform\">\n"
            "        <Time Value=\"%.17g\"/>\n"
            "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
            "NodesPerElement=\"1\"/>\n"
            "        <Geometry GeometryType=\"XYZ\">\n",
            k, d->time[k], d->n);
    put_slab(f, d, k, "/particles/grains/position/value", 3);
    fprintf(f,
            "        </Geometry>\n"
            "        <Attribute Name=\"Radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            "          <DataItem Dimensions=\"%zu\" NumberType=\"Float\" Precision=\"8\" "
            "Format=\"HDF\">%s:/particles/grains/radius</DataItem>\n"
            "        </Attribute>\n"
            "        <Attribute Name=\"Id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            "          <DataItem Dimensions=\"%zu\" NumberType=\"UInt\" Precision=\"4\" "
            "Format=\"HDF\">%s:/particles/grains/id</DataItem>\n"
            "        </Attribute>\n"
            "        <Attribute Name=\"Velocity\" AttributeType=\"Vector\" Center=\"Node\">\n",
            d->n, d->h5name, d->n, d->h5name);
    put_slab(f, d, k, "/particles/grains/velocity/value", 3);
    fprintf(f, "        </Attribute>\n      </Grid>\n");
  }
  fprintf(f, "    </Grid>\n  </Domain>\n</Xdmf>\n");
  if (fflush(f) != 0 || ferror(f) || fsync(fileno(f)) != 0) {
    rc = gp_error_set(err, GP_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
    fclose(f);
    goto end;
  }
  if (fclose(f) != 0) {
    rc = gp_error_set(err, GP_ERR_IO, "cannot close %s: %s", tmp, strerror(errno));
    goto end;
  }
  rc = gp_file_replace(tmp, xmf_path, NULL, err);
end:
  if (rc != GP_OK) unlink(tmp);
  gp_free(tmp);
  return rc;
}
