<!-- Mitsuba 3: fov along fov_axis on a 16 × 12 film. tests/import_constructs.rs renders it
     with the default `axis` replaced by x, y, smaller, larger and diagonal, against
     m_fov.toml with the fov and fov_axis that each means. -->
<scene version="3.0.0">
    <default name="axis" value="x"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <string name="fov_axis" value="$axis"/>
        <transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="2"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="16"/>
            <integer name="height" value="12"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <integrator type="path"><integer name="max_depth" value="3"/></integrator>
    <shape type="cube">
        <transform name="to_world"><rotate x="1" y="1" angle="35"/></transform>
    </shape>
    <emitter type="constant"/>
</scene>
